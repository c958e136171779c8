function session_free(s)
%SESSION_FREE Frees a session (its scene lives on in any session_scene handle).
otforce_mex('session_free', s);
end
