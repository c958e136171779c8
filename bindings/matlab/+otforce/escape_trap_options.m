function o = escape_trap_options(fit, varargin)
%ESCAPE_TRAP_OPTIONS O = otforce.escape_trap_options(fit, [escape_opts], [trap_opts]): trap
%   options (for otforce.trap_new) from an escape calibration made with escape_opts.
o = otforce_mex('escape_trap_options', fit, varargin{:});
end
