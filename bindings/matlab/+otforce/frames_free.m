function frames_free(f)
%FRAMES_FREE Frees a frames handle; using it afterwards is an error.
otforce_mex('frames_free', f);
end
