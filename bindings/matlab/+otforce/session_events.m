function events = session_events(s)
%SESSION_EVENTS Drains up to 256 events, oldest first: a struct array of kind, device,
%   status, sphere_id, time_s, sequence (kinds: constants().EVENT_*).
events = otforce_mex('session_events', s);
end
