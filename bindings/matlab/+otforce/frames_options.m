function opts = frames_options(f)
%FRAMES_OPTIONS The options a frames handle was made with, as a struct.
opts = otforce_mex('frames_get_options', f);
end
