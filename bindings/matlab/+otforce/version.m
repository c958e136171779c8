function v = version()
%VERSION Run-time libotforce version, e.g. '0.1.0'.
v = otforce_mex('version');
end
