function teleop_engage(tele, stylus_mm, time_s)
%TELEOP_ENGAGE Engages at the stylus position: no jump, the force ramps in, faults clear.
otforce_mex('teleop_engage', tele, stylus_mm, time_s);
end
