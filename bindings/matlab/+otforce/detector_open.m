function d = detector_open(uri, opts)
%DETECTOR_OPEN D = otforce.detector_open(uri, [opts]) opens the position detector named by
%   uri (otforce/detector.h): a quadrant photodiode through a DAQ card
%   ('comedi:///dev/comedi0?channels=0,1&rate_hz=2000'), the simulated rig's
%   ('sim:?world=NAME') or a recorded trace ('replay:/data/trace.csv?pace=rows'); any
%   backend the drivers library knows, passed through unchanged. opts has timeout_s.
%   Free with otforce.detector_free.
if nargin < 2
  d = otforce_mex('detector_open', uri);
else
  d = otforce_mex('detector_open', uri, opts);
end
end
