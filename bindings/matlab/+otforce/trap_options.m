function o = trap_options(t)
%TRAP_OPTIONS The options the trap was made with.
o = otforce_mex('trap_get_options', t);
end
