function set_pattern(s, anchor_id, angles_deg)
%SET_PATTERN Sets the binding pattern: angles (degrees, from +x toward +y) around an anchor.
otforce_mex('scene_set_pattern', s, anchor_id, angles_deg);
end
