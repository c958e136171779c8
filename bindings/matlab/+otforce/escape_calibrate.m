function [fit, ramp_escape_um_s] = escape_calibrate(ramp, t_s, stage_velocity_um_s, offset_x_um, offset_y_um, varargin)
%ESCAPE_CALIBRATE Escape-force calibration from ramp samples (vectors of one length; a NaN
%   offset marks a lost bead) with [opts] (see otforce.escape_options). Returns the fit
%   (check fit.converged) and each ramp's escape speed in ascending ramp id.
[fit, ramp_escape_um_s] = otforce_mex('escape_calibrate', ramp, t_s, stage_velocity_um_s, offset_x_um, offset_y_um, varargin{:});
end
