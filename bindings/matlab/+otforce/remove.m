function remove(s, id)
%REMOVE Removes an object.
otforce_mex('scene_remove', s, id);
end
