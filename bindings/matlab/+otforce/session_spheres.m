function spheres = session_spheres(s)
%SESSION_SPHERES The spheres the session knows: a struct array of id, role, position_um,
%   radius_um, flags (constants().SPHERE_IN_VIEW, SPHERE_SEEN, SPHERE_HELD).
spheres = otforce_mex('session_spheres', s);
end
