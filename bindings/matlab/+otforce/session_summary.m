function [summary, text] = session_summary(s)
%SESSION_SUMMARY The outcome (constants().OUTCOME_*), valid, invalid_reasons, the failed
%   device and status, and the counts so far; text is the outcome in words.
[summary, text] = otforce_mex('session_summary', s);
end
