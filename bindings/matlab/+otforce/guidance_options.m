function opts = guidance_options(g)
%GUIDANCE_OPTIONS The options of a guidance handle, as a struct.
opts = otforce_mex('guidance_get_options', g);
end
