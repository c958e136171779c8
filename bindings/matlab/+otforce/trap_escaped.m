function e = trap_escaped(t, offset_um)
%TRAP_ESCAPED True if a bead at offset_um is past the trap's force maximum.
e = otforce_mex('trap_escaped', t, offset_um);
end
