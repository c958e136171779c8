function [ids, depth_um, normal] = contacts(s, center_um, radius_um)
%CONTACTS The committed objects a sphere of radius_um at center_um penetrates: their
%   ids, depths (um) and unit normals N-by-3 from each object toward the sphere.
[ids, depth_um, normal] = otforce_mex('scene_contacts', s, center_um, radius_um);
end
