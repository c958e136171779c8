function plan = plan_path(g, start_um, varargin)
%PLAN_PATH A collision-free path to the goal: a struct with points_um (N-by-3), outcome
%   (otforce.constants().PLAN_*), iterations, length_um and end_um. opts: otf_plan_options fields.
plan = otforce_mex('plan_path', g, start_um, varargin{:});
end
