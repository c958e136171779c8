function out = teleop_tick(tele, in)
%TELEOP_TICK One tick. in has any of faults, time_s, stylus_mm, stylus_velocity_mm_s,
%   haptic_age_s, stage_age_s, camera_age_s (0 when absent); out has flags, force_N,
%   stage_target_um, trapped_um, field_N, fixture_N, drag_N.
out = otforce_mex('teleop_tick', tele, in);
end
