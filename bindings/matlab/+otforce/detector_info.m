function info = detector_info(d)
%DETECTOR_INFO INFO = otforce.detector_info(d): channels (a cell row of channel names, in
%   the order detector_read returns them), range_V (channels-by-2: min and max volts),
%   device_info (what the device said at open, one key=value line each) and fault (0 while
%   healthy, else the status that faulted the handle).
info = otforce_mex('detector_info', d);
end
