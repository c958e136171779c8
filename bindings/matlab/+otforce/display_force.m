function force_N = display_force(f, particle_force_pN)
%DISPLAY_FORCE Particle force (pN) to displayed force (N).
force_N = otforce_mex('frames_display_force', f, particle_force_pN);
end
