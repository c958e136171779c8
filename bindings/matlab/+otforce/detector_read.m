function [volts, sample] = detector_read(d)
%DETECTOR_READ [VOLTS, SAMPLE] = otforce.detector_read(d): the newest sample, a row of
%   volts per channel, without waiting for the device; SAMPLE has channel_count, time_s
%   (CLOCK_MONOTONIC s, the clock of otforce.session_bead_offset), index, skipped and
%   saturated (bit c: channel c at an end of its range). A recording past its last row
%   raises otforce:E_END_OF_STREAM.
[volts, sample] = otforce_mex('detector_read', d);
end
