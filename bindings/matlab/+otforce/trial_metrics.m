function m = trial_metrics(scene, t_s, trapped_xyz_um)
%TRIAL_METRICS The paper's measures of one trial (otforce/metrics.h): times t_s and the
%   trapped sphere's centres (N-by-3, um) against a committed scene with a binding site.
m = otforce_mex('metrics_trial', scene, t_s, trapped_xyz_um);
end
