function f_pN = trap_drag(t, stage_velocity_um_s)
%TRAP_DRAG Wall-corrected drag (N-by-3, pN) at N-by-3 stage velocities (um/s).
f_pN = otforce_mex('trap_drag', t, stage_velocity_um_s);
end
