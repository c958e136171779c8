function session_engage(s)
%SESSION_ENGAGE The operator's explicit engage: the next tick re-indexes and ramps the
%   force in. Refused once the session has an outcome.
otforce_mex('session_engage', s);
end
