function set_goal(s, goal_um)
%SET_GOAL Sets the goal of the attractive field.
otforce_mex('scene_set_goal', s, goal_um);
end
