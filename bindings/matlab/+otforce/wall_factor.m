function f = wall_factor(radius_um, height_um, motion)
%WALL_FACTOR Wall correction gamma/gamma0 for a sphere whose centre is height_um above
%   the glass: 'parallel' (Faxen, the default) or 'perpendicular' (Brenner).
if nargin < 3
  motion = 'parallel';
end
c = otforce_mex('constants');
switch lower(motion)
  case 'parallel'
    m = c.WALL_PARALLEL;
  case 'perpendicular'
    m = c.WALL_PERPENDICULAR;
  otherwise
    error('otforce:bad_argument', 'otforce.wall_factor: motion is ''%s''; use ''parallel'' or ''perpendicular''', motion);
end
f = otforce_mex('physics_wall_factor', m, radius_um, height_um);
end
