function force_pN = particle_force(f, display_force_N)
%PARTICLE_FORCE Displayed force (N) to particle force (pN).
force_pN = otforce_mex('frames_particle_force', f, display_force_N);
end
