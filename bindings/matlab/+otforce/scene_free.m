function scene_free(s)
%SCENE_FREE Frees a scene handle.
otforce_mex('scene_free', s);
end
