#include "calibration/distributions.hpp"

#include <cmath>

#include "core/constants.hpp"

namespace otf::calibration {

double normal_quantile(double p) {
    // Start from a logistic approximation, then Newton steps on Phi(z) - p.
    double z = std::log(p / (1.0 - p)) / 1.702;
    for (int i = 0; i < 60; ++i) {
        const double cdf = 0.5 * std::erfc(-z / std::sqrt(2.0));
        const double pdf = std::exp(-0.5 * z * z) / std::sqrt(2.0 * constants::pi);
        if (!(pdf > 0.0)) break;
        const double step = (cdf - p) / pdf;
        z -= step;
        if (std::fabs(step) < 1e-15 * (1.0 + std::fabs(z))) break;
    }
    return z;
}

double two_sided_z(double confidence) { return normal_quantile(0.5 + 0.5 * confidence); }

}  // namespace otf::calibration
