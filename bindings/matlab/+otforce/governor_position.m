function p = governor_position(gov)
%GOVERNOR_POSITION The commanded position (um).
p = otforce_mex('governor_position', gov);
end
