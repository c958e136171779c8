function [fit, residuals_um_s] = height_fit(radius_um, nominal_height_um, escape_velocity_um_s)
%HEIGHT_FIT Fits v(h) = v_bulk / faxen(r, h + offset) to escape speeds at nominal heights.
[fit, residuals_um_s] = otforce_mex('height_fit_escapes', radius_um, nominal_height_um, escape_velocity_um_s);
end
