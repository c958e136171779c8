function f = escape_force(escape_speed_um_s, radius_um, viscosity_pa_s)
%ESCAPE_FORCE Escape force gamma0*v (pN), Visscher, Gross and Block 1996.
f = otforce_mex('physics_escape_force', escape_speed_um_s, radius_um, viscosity_pa_s);
end
