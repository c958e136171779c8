function offset_um = trap_step(t, offset_um, stage_velocity_um_s, dt_s)
%TRAP_STEP One overdamped Langevin step of dt_s: the bead's offset (1-by-3, um) after it.
offset_um = otforce_mex('trap_step', t, offset_um, stage_velocity_um_s, dt_s);
end
