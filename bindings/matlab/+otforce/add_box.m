function add_box(s, id, center_um, half_extent_um)
%ADD_BOX Adds an axis-aligned box obstacle.
otforce_mex('scene_add_box', s, id, center_um, half_extent_um);
end
