function f = frames_new(varargin)
%FRAMES_NEW F = otforce.frames_new([opts]) makes a frames handle; opts is a struct with any of
%   pixel_size_um, image_px_per_haptic_mm, display_N_per_pN. Free it with otforce.frames_free.
f = otforce_mex('frames_new', varargin{:});
end
