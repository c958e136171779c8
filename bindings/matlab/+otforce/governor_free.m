function governor_free(gov)
%GOVERNOR_FREE Frees a governor handle.
otforce_mex('governor_free', gov);
end
