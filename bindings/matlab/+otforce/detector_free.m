function detector_free(d)
%DETECTOR_FREE Stops the detector's I/O, closes the device and frees the handle.
otforce_mex('detector_free', d);
end
