function eta = water_viscosity(temperature_c)
%WATER_VISCOSITY Viscosity of water (Pa s), Huber et al. 2009; 0 <= temperature_c <= 100.
eta = otforce_mex('physics_water_viscosity', temperature_c);
end
