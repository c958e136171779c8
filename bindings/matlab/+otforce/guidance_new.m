function g = guidance_new(s, f, varargin)
%GUIDANCE_NEW G = otforce.guidance_new(scene, frames, [opts]); opts has any fields of
%   otf_guidance_options (alpha_N_per_mm, beta_mm2_per_N, goal_kernel, force_max_N, ...).
g = otforce_mex('guidance_new', s, f, varargin{:});
end
