function session_finish(s, reason)
%SESSION_FINISH Ends the session: reason constants().FINISH_TIME_LIMIT or FINISH_INTERRUPTED.
otforce_mex('session_finish', s, reason);
end
