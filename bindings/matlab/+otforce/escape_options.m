function o = escape_options(varargin)
%ESCAPE_OPTIONS The escape-ramp options: the library's defaults, overwritten by [opts].
o = otforce_mex('escape_options', varargin{:});
end
