function out = session_tick(s, in)
%SESSION_TICK One haptic tick. in has any of buttons, time_s, stylus_mm,
%   stylus_velocity_mm_s, haptic_age_s, stage_age_s, stage_measured_um,
%   stage_measured_age_s, stage_measured, haptic_status, stage_status, camera_status,
%   bead_offset_um, bead_offset_time_s, bead_offset_measured (0 when absent); out has flags,
%   force_N, stage_target_um, trapped_um, field_N, fixture_N, drag_N, lost_periods,
%   trap_force_pN (the filtered optical force on the bead), feedback_N (the trap channel).
out = otforce_mex('session_tick', s, in);
end
