function o = psd_options(varargin)
%PSD_OPTIONS The power-spectrum options: the library's defaults, overwritten by [opts].
o = otforce_mex('psd_options', varargin{:});
end
