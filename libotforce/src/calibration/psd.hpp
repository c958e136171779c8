// Equipartition, passive and active power-spectrum calibration of a trapped bead's trace
// (physics.md section 6: beyond the paper, and what labs use daily).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "calibration/psd_model.hpp"
#include "core/options.hpp"
#include "otforce/calibration.h"

namespace otf::calibration {

otf_psd_options psd_defaults();
const std::array<FieldSpan, 18>& psd_option_fields();
const std::array<FieldSpan, 41>& psd_result_fields();
otf_psd_drive drive_defaults();
const std::array<FieldSpan, 3>& drive_fields();

// The averaged periodogram at frequencies k fs / N, k = 1 .. N/2 - 1 (two-sided density,
// in um^2/Hz for um and nm traces, V^2/Hz for volts).
struct Spectrum {
    std::vector<double> frequency_hz;
    std::vector<double> power;
    std::size_t block_length = 0;
    std::size_t block_count = 0;
};

Spectrum averaged_spectrum(const otf_psd_options& options, const double* x, std::size_t count,
                           double sample_rate_hz);

// A passive calibration; spectrum_out (may be null) receives the spectrum and
// parameters_out (may be null) the fitted model's parameters, for plots.
otf_psd_result calibrate_psd(const otf_psd_options& options, const double* x, std::size_t count,
                             double sample_rate_hz, Spectrum* spectrum_out,
                             PsdParameters* parameters_out);

otf_psd_result calibrate_psd_active(const otf_psd_options& options, const otf_psd_drive& drive,
                                    const double* signal, const double* stage_um,
                                    std::size_t count, double sample_rate_hz);

}  // namespace otf::calibration
