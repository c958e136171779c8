function session_disengage(s)
%SESSION_DISENGAGE The clutch: zero force and a held stage until the next engage.
otforce_mex('session_disengage', s);
end
