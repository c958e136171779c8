function gamma = stokes_drag(radius_um, viscosity_pa_s)
%STOKES_DRAG Stokes drag coefficient 6*pi*eta*r (pN s/um).
gamma = otforce_mex('physics_stokes_drag', radius_um, viscosity_pa_s);
end
