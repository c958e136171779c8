function move(s, id, center_um)
%MOVE Moves an object so that its centre is at center_um.
otforce_mex('scene_move', s, id, center_um);
end
