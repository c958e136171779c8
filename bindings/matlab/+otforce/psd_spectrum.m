function [f_hz, power_um2_per_hz, model_um2_per_hz] = psd_spectrum(x_um, sample_rate_hz, varargin)
%PSD_SPECTRUM The averaged spectrum the fit sees and the fitted model, for plots.
[f_hz, power_um2_per_hz, model_um2_per_hz] = otforce_mex('psd_spectrum', x_um, sample_rate_hz, varargin{:});
end
