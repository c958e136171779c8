function tele = teleop_new(guidance, governor, frames, varargin)
%TELEOP_NEW A teleoperation tick over guidance and governor, which must stay open while it
%   lives; [opts] has any of beam_camera_um, haptic_stale_s, stage_stale_s, camera_stale_s.
tele = otforce_mex('teleop_new', guidance, governor, frames, varargin{:});
end
