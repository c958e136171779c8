function tele = teleop_new(guidance, governor, frames, opts)
%TELEOP_NEW A teleoperation tick over guidance and governor, which it keeps alive. opts must
%   set beam_camera_um (no default is safe) and may set haptic_stale_s, stage_stale_s,
%   camera_stale_s, max_force_step_N, max_tick_gap_s.
tele = otforce_mex('teleop_new', guidance, governor, frames, opts);
end
