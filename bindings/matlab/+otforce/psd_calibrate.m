function fit = psd_calibrate(x_um, sample_rate_hz, varargin)
%PSD_CALIBRATE Power-spectrum and equipartition calibration of a trace, with [opts]
%   (see otforce.psd_options). Check fit.converged.
fit = otforce_mex('psd_calibrate', x_um, sample_rate_hz, varargin{:});
end
