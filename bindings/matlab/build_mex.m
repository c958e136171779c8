function build_mex(prefix, outdir)
%BUILD_MEX build_mex(prefix, [outdir]) builds the otforce MEX gateway otforce_mex.c against
%   libotforce and libotforce_drivers installed under prefix (e.g. '/opt/otforce'), into outdir (default: this
%   folder), in MATLAB with mex or in GNU Octave with mkoctfile --mex. Then
%   addpath(outdir) and addpath(this folder) give the +otforce package. From a shell:
%     octave --eval "addpath('/opt/otforce/share/otforce/matlab'); build_mex('/opt/otforce', pwd)"
here = fileparts(mfilename('fullpath'));
if nargin < 2
  outdir = here;
end
include = fullfile(prefix, 'include');
libdir = fullfile(prefix, 'lib');
if ~exist(fullfile(include, 'otforce', 'otforce.h'), 'file')
  error('otforce:bad_argument', 'build_mex: no otforce/otforce.h under %s', include);
end
source = fullfile(here, 'otforce_mex.c');
if exist('OCTAVE_VERSION', 'builtin')
  [out, status] = mkoctfile('--mex', ['-I' include], ['-L' libdir], '-lotforce_drivers', ...
                            '-lotforce', ['-Wl,-rpath,' libdir], '-o', fullfile(outdir, 'otforce_mex.mex'), source);
  if status ~= 0
    error('otforce:build', 'build_mex: mkoctfile failed:\n%s', out);
  end
else
  mex('-R2017b', ['-I' include], ['-L' libdir], '-lotforce_drivers', '-lotforce', ...
      ['LDFLAGS=$LDFLAGS -Wl,-rpath,' libdir], '-outdir', outdir, source);
end
end
