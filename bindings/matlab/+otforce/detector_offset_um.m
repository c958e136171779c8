function offset_um = detector_offset_um(volts, zero_V, rd_um_per_V)
%DETECTOR_OFFSET_UM OFFSET_UM = otforce.detector_offset_um(volts, zero_V, rd_um_per_V): the
%   bead's offset from the trap centre, Rd (V - V0) per channel (docs/physics.md section 6),
%   with Rd from a calibration's displacement sensitivity; zero_V may be [] (0 V at the
%   centre). Give otforce.session_bead_offset the x, y (and z) offsets.
offset_um = otforce_mex('detector_offset_um', volts, zero_V, rd_um_per_V);
end
