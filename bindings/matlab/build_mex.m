function build_mex(prefix)
%BUILD_MEX Builds the otforce MEX gateway in MATLAB against libotforce installed under
%   prefix (e.g. '/opt/otforce'); then addpath this folder. In GNU Octave the CMake build
%   makes otforce_mex.mex with mkoctfile --mex instead.
here = fileparts(mfilename('fullpath'));
mex('-R2017b', ['-I' fullfile(prefix, 'include')], ['-L' fullfile(prefix, 'lib')], '-lotforce', ...
    ['LDFLAGS=$LDFLAGS -Wl,-rpath,' fullfile(prefix, 'lib')], ...
    '-outdir', here, fullfile(here, 'otforce_mex.c'));
end
