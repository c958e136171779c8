function frame = vision_render(spheres, width, height, options)
%VISION_RENDER The synthetic camera: a height-by-width uint16 frame (uint8 with
% options.pixel_format = 8) of spheres, an N-by-4 matrix [x_px y_px radius_px kind].
% options: fields of otf_render_options (snr, psf_sigma_px, seed is fixed at 1, ...).
if nargin < 4
  frame = otforce_mex('vision_render', spheres, width, height);
else
  frame = otforce_mex('vision_render', spheres, width, height, options);
end
end
