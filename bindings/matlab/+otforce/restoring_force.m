function f_pN = restoring_force(t, offset_um)
%RESTORING_FORCE Restoring force (N-by-3, pN) at N-by-3 offsets (um) from the trap centre.
f_pN = otforce_mex('trap_restoring_force', t, offset_um);
end
