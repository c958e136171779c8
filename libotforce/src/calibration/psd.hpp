// Equipartition and power-spectrum calibration of a trapped bead's position trace
// (SPEC section 6: beyond the paper, and what labs use daily).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "core/options.hpp"
#include "otforce/calibration.h"

namespace otf::calibration {

otf_psd_options psd_defaults();
const std::array<FieldSpan, 8>& psd_option_fields();
const std::array<FieldSpan, 15>& psd_result_fields();

// The averaged periodogram at frequencies k fs / N, k = 1 .. N/2 - 1 (two-sided density).
struct Spectrum {
    std::vector<double> frequency_hz;
    std::vector<double> power_um2_per_hz;
    std::size_t block_length = 0;
    std::size_t block_count = 0;
};

Spectrum averaged_spectrum(const otf_psd_options& options, const double* x_um, std::size_t count,
                           double sample_rate_hz);

// The expected spectrum of a sampled, optionally exposure-averaged, OU process.
double model_power(double frequency_hz, double corner_hz, double diffusion_um2_s,
                   double sample_rate_hz, double exposure_s);

otf_psd_result calibrate_psd(const otf_psd_options& options, const double* x_um,
                             std::size_t count, double sample_rate_hz, Spectrum* spectrum_out);

}  // namespace otf::calibration
