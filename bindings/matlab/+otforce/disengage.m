function disengage(g)
%DISENGAGE Zero total force until the next engage (the clutch).
otforce_mex('guidance_disengage', g);
end
