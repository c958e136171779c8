function fit = fit_learning_curve(trial, value, varargin)
%FIT_LEARNING_CURVE FIT = otforce.fit_learning_curve(trial, value, [relative_tolerance])
%   fits value = a exp(-b trial) + c (otforce/learning.h): a, b, c, their standard errors,
%   r2, rms_residual and the steady-state trial at relative_tolerance (default 0.05).
%   Check fit.converged.
fit = otforce_mex('learning_fit_curve', trial, value, varargin{:});
end
