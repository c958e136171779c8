// The expected periodogram of a trapped bead's trace as a function of its parameters:
// the sampled Ornstein-Uhlenbeck spectrum (aliased), seen through the detector (none, a
// photodiode's filter, a camera's exposure), or the hydrodynamically correct spectrum
// (physics.md section 6).
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "otforce/calibration.h"

namespace otf::calibration {

// What a fit varies. diode_hz and alpha matter only for the photodiode model.
struct PsdParameters {
    double corner_hz = 0;
    double diffusion = 0;  // in the trace's unit^2 / s
    double diode_hz = 0;
    double alpha = 1;
    double noise = 0;      // the white floor, in the trace's unit^2 / Hz (two-sided)
};

// The model at fixed frequencies. The frequency-only parts are computed once, so a fit
// pays only for what depends on the parameters.
class SpectrumModel {
public:
    SpectrumModel(const otf_psd_options& options, double sample_rate_hz,
                  std::vector<double> frequency_hz);
    void evaluate(const PsdParameters& p, std::vector<double>& power) const;
    // The detector's power gain at f: |H(f)|^2 of the diode, sinc^2 of the camera's
    // exposure, or 1. A sinusoid at f reaches the data scaled by it.
    double detector_gain(const PsdParameters& p, double f) const;

private:
    int detector_;
    double sample_rate_hz_, exposure_s_;
    bool hydrodynamic_;
    Eigen::ArrayXd cos_theta_;
    // Hydrodynamic images f + n fs, |n| <= near: numerator, the two parts of the
    // denominator (f_c - g)^2 + h^2 and the image's frequency squared (for the diode);
    // the far images' sums are fc-independent (tail, and tail over f^2 for the diode).
    std::size_t terms_ = 0;
    std::vector<double> numerator_, g_, h_, image_f2_, tail_, tail_over_f2_;
};

}  // namespace otf::calibration
