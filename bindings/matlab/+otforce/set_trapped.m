function set_trapped(s, id)
%SET_TRAPPED Makes sphere id the trapped sphere.
otforce_mex('scene_set_trapped', s, id);
end
