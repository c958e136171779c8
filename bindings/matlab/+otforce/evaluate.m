function forces = evaluate(g, trapped_um, stylus_velocity_mm_s, time_s)
%EVALUATE One haptic tick: a struct with total_N, field_N, fixture_N, drag_N (1-by-3, N),
%   potential_N_mm, ramp, unsaturated_N and flags (otforce.constants().GUIDANCE_*).
forces = otforce_mex('guidance_evaluate', g, trapped_um, stylus_velocity_mm_s, time_s);
end
