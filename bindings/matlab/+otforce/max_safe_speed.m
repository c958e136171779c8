function v = max_safe_speed(bulk_escape_speed_um_s, radius_um, height_um)
%MAX_SAFE_SPEED Highest safe stage speed (um/s) at height_um: the bulk escape speed over Faxen's factor.
v = otforce_mex('physics_max_safe_speed', bulk_escape_speed_um_s, radius_um, height_um);
end
