function add_sphere(s, id, role, center_um, radius_um)
%ADD_SPHERE Adds a sphere; role is otforce.constants().ROLE_ANCHOR, ROLE_MOBILE or ROLE_OBSTACLE.
otforce_mex('scene_add_sphere', s, id, role, center_um, radius_um);
end
