function count = session_frame(s, frame, exposure_time_s, varargin)
%SESSION_FRAME One camera frame (a uint8 or uint16 matrix) exposed at exposure_time_s
%   (seconds on the ticks' clock); [stage_um], the stage at the exposure, else the session's
%   own history places it. Returns how many spheres the session knows.
count = otforce_mex('session_frame', s, frame, exposure_time_s, varargin{:});
end
