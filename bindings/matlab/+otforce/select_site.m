function select_site(s, k)
%SELECT_SITE Selects binding site k (1-based, as angles_deg of set_pattern): the goal
%   moves there and the virtual fixture guides along its line.
if ~(isnumeric(k) && isscalar(k) && k >= 1 && k == fix(k))
  error('otforce:bad_argument', 'otforce.select_site: k must be a whole number >= 1');
end
otforce_mex('scene_select_site', s, k - 1);
end
