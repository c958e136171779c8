function [stage_um, flags] = governor_step(gov, target_um, dt_s)
%GOVERNOR_STEP One step toward target_um over dt_s: the stage command and the limits that acted.
[stage_um, flags] = otforce_mex('governor_step', gov, target_um, dt_s);
end
