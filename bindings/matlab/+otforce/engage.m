function engage(g, time_s)
%ENGAGE Starts the force ramp-in at time_s.
otforce_mex('guidance_engage', g, time_s);
end
