function s = session_new(stage_um, opts, escape)
%SESSION_NEW A rig session (otforce/session.h) with the stage at stage_um. opts must set
%   beam_camera_um, where the beam sits in the camera frame (um); it may set any other field
%   of otf_session_options (pixel_size_um, travel_min_um, travel_max_um, max_speed_um_s,
%   force_max_N, damping_N_s_per_mm, ...). escape, a result of escape_calibrate, sets the
%   speed limit and the damping. Free with session_free.
if nargin < 3
  s = otforce_mex('session_new', stage_um, opts);
else
  s = otforce_mex('session_new', stage_um, opts, escape);
end
end
