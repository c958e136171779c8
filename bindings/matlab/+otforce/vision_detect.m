function spheres = vision_detect(frame, options)
%VISION_DETECT The spheres of one uint8 or uint16 frame: a struct array with id, kind
% (constants().SPHERE_*), x_px, y_px (x the column, y the row, 0 at the first pixel's
% centre), radius_px, x_um, y_um, radius_um, intensity, sigma_px and sigma_radius_px
% (NaN when the fit gives no standard error), model (otf_image_model), flags
% (otf_sphere_flag bits) and quality (0-1). options: fields of otf_vision_options
% (pixel_size_um, min_radius_px, max_radius_px, contrast, refine: 0 the profile fit,
% 1 none, ...).
if nargin < 2
  spheres = otforce_mex('vision_detect', frame);
else
  spheres = otforce_mex('vision_detect', frame, options);
end
end
