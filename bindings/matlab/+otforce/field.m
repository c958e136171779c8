function [force_N, potential_N_mm] = field(g, points_um)
%FIELD The field alone at the N-by-3 points: forces N-by-3 (N), potentials N-by-1 (N mm).
[force_N, potential_N_mm] = otforce_mex('guidance_field', g, points_um);
end
