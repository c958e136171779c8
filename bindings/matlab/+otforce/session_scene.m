function scene = session_scene(s)
%SESSION_SCENE A scene handle on the session's scene (binding_sites, trial_metrics); read it
%   only, and free it with scene_free.
scene = otforce_mex('session_scene', s);
end
