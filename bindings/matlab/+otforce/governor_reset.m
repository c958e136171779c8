function governor_reset(gov, position_um)
%GOVERNOR_RESET Sets the commanded position.
otforce_mex('governor_reset', gov, position_um);
end
