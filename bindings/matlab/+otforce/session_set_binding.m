function session_set_binding(s, anchor_id, angles_deg, varargin)
%SESSION_SET_BINDING The task: bind the sphere the beam holds to anchor_id at angles_deg;
%   [site] (0-based, default 0), [trapped_id] (default 0: the sphere the beam holds).
otforce_mex('session_set_binding', s, anchor_id, angles_deg, varargin{:});
end
