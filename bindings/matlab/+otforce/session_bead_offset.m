function session_bead_offset(s, offset_um, time_s)
%SESSION_BEAD_OFFSET A measured offset of the bead from the beam (3-vector, um) at time_s
%   (CLOCK_MONOTONIC, s), from a loop of its own (a camera ROI); the next session_tick takes
%   it. session_tick's in.bead_offset_um, bead_offset_time_s and bead_offset_measured are
%   the other way in.
otforce_mex('session_bead_offset', s, offset_um, time_s);
end
