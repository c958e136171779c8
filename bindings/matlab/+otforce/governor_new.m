function gov = governor_new(start_um, varargin)
%GOVERNOR_NEW GOV = otforce.governor_new(start_um, [opts]); opts has any of max_speed_um_s,
%   travel_min_um, travel_max_um, max_dt_s.
gov = otforce_mex('governor_new', start_um, varargin{:});
end
