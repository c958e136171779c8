function s = scene_new(varargin)
%SCENE_NEW S = otforce.scene_new([opts]) makes an empty scene; opts.spatial_index is
%   otforce.constants().INDEX_GRID (default) or INDEX_NONE. Free it with otforce.scene_free.
s = otforce_mex('scene_new', varargin{:});
end
