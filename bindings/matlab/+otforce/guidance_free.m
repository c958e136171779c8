function guidance_free(g)
%GUIDANCE_FREE Frees a guidance handle.
otforce_mex('guidance_free', g);
end
