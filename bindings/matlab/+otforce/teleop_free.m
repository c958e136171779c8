function teleop_free(tele)
%TELEOP_FREE Frees a teleop handle.
otforce_mex('teleop_free', tele);
end
