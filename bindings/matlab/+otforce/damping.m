function b = damping(g)
%DAMPING The damping rendered (N s/mm): min(damping, device_max_damping).
b = otforce_mex('guidance_damping', g);
end
