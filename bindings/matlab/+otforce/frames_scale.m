function s = frames_scale(f, from_frame, to_frame)
%FRAMES_SCALE Lengths in to_frame per unit length in from_frame (frames: otforce.constants().FRAME_*).
s = otforce_mex('frames_scale', f, from_frame, to_frame);
end
