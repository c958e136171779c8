function commit(s)
%COMMIT Publishes the scene's edits to the guidance handles that read it.
otforce_mex('scene_commit', s);
end
