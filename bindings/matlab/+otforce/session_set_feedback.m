function session_set_feedback(s, mode, gain_N_per_pN)
%SESSION_SET_FEEDBACK What the operator feels from the next tick: mode
%   constants().FEEDBACK_GUIDANCE (the paper), FEEDBACK_TRAP (the measured trap force) or
%   FEEDBACK_BOTH, and the gain in N per pN (>= 0). A bad mode or gain is refused.
otforce_mex('session_set_feedback', s, mode, gain_N_per_pN);
end
