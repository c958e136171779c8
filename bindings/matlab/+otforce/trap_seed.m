function trap_seed(t, seed)
%TRAP_SEED Reseeds the trap's generator (a whole number up to 2^53); a new trap has seed 0.
otforce_mex('trap_seed', t, seed);
end
