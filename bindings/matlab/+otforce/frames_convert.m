function out = frames_convert(f, from_frame, to_frame, xyz)
%FRAMES_CONVERT Converts the N-by-3 points xyz from one frame to another.
out = otforce_mex('frames_convert', f, from_frame, to_frame, xyz);
end
