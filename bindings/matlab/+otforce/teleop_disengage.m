function teleop_disengage(tele)
%TELEOP_DISENGAGE The clutch: zero force and a held stage until the next engage.
otforce_mex('teleop_disengage', tele);
end
