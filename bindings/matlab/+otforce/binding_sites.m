function xyz = binding_sites(s)
%BINDING_SITES The committed pattern's binding sites, N-by-3 (um).
xyz = otforce_mex('scene_binding_sites', s);
end
