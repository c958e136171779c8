function spheres = vision_detect(frame, options)
%VISION_DETECT The spheres of one uint8 or uint16 frame: a struct array with id, kind
% (constants().SPHERE_*), x_px, y_px (x the column, y the row, 0 at the first pixel's
% centre), radius_px, x_um, y_um, radius_um, intensity and sigma_px. options: fields of
% otf_vision_options (pixel_size_um, min_radius_px, max_radius_px, ...).
if nargin < 2
  spheres = otforce_mex('vision_detect', frame);
else
  spheres = otforce_mex('vision_detect', frame, options);
end
end
