function session_set_goal(s, goal_um, varargin)
%SESSION_SET_GOAL The task: steer the sphere the beam holds (or [trapped_id]) to goal_um.
otforce_mex('session_set_goal', s, goal_um, varargin{:});
end
