function t = trap_new(varargin)
%TRAP_NEW T = otforce.trap_new([opts]): a model of the optical trap (otforce/trap.h);
%   opts has any of radius_um, temperature_c, height_um, stiffness_x/y/z_pN_per_um,
%   escape_force_pN. Free it with otforce.trap_free.
t = otforce_mex('trap_new', varargin{:});
end
