function add_capsule(s, id, end_a_um, end_b_um, radius_um)
%ADD_CAPSULE Adds a capsule obstacle: the segment end_a..end_b swept by a ball.
otforce_mex('scene_add_capsule', s, id, end_a_um, end_b_um, radius_um);
end
