function trap_free(t)
%TRAP_FREE Frees a trap handle; its id is dead afterwards.
otforce_mex('trap_free', t);
end
