function stage_um = session_stage_at(s, time_s)
%SESSION_STAGE_AT Where the session places the stage at time_s.
stage_um = otforce_mex('session_stage_at', s, time_s);
end
