function count = session_detections(s, spheres, width, height, exposure_time_s, varargin)
%SESSION_DETECTIONS session_frame for detections made elsewhere: spheres N-by-4, rows
%   [x_px y_px radius_px kind] in camera pixels of a width-by-height frame; [stage_um].
count = otforce_mex('session_detections', s, spheres, width, height, exposure_time_s, varargin{:});
end
