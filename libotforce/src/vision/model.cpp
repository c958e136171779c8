#include "vision/model.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace otf::vision {

namespace {

// exp(-x) I0(x) for x >= 0: Abramowitz and Stegun 9.8.1 and 9.8.2 (relative error < 2e-7).
double bessel_i0_scaled(double x) {
    if (x <= 3.75) {
        const double t = (x / 3.75) * (x / 3.75);
        const double i0 =
            1.0 + t * (3.5156229 + t * (3.0899424 + t * (1.2067492 +
                  t * (0.2659732 + t * (0.0360768 + t * 0.0045813)))));
        return i0 * std::exp(-x);
    }
    const double t = 3.75 / x;
    const double p = 0.39894228 + t * (0.01328592 + t * (0.00225319 + t * (-0.00157565 +
                     t * (0.00916281 + t * (-0.02057706 + t * (0.02635537 +
                     t * (-0.01647633 + t * 0.00392377)))))));
    return p / std::sqrt(x);
}

}  // namespace

namespace normal_table {
double cdf[size];
double pdf[size];
namespace {
const bool filled = [] {
    for (int i = 0; i < size; ++i) {
        const double u = -limit + i * step;
        cdf[i] = 0.5 * std::erfc(-u / std::sqrt(2.0));
        pdf[i] = std::exp(-0.5 * u * u) / std::sqrt(2.0 * M_PI);
    }
    return true;
}();
}  // namespace
}  // namespace normal_table

double disc_coverage_exact(double rho, double radius, double sigma) {
    // P(rho) = integral over 0 <= r <= R of (r/s^2) exp(-(r - rho)^2 / 2s^2) I0e(r rho/s^2),
    // the radial integral of the Gaussian about the point; outside rho +- 9 s it is < 1e-18.
    const double s2 = sigma * sigma;
    const double lo = std::max(0.0, rho - 9.0 * sigma);
    const double hi = std::min(radius, rho + 9.0 * sigma);
    if (hi <= lo) return rho > radius ? 0.0 : 1.0;
    const int n = 240;  // Simpson intervals, even
    const double h = (hi - lo) / n;
    double sum = 0.0;
    for (int i = 0; i <= n; ++i) {
        const double r = lo + i * h;
        const double f = (r / s2) * std::exp(-(r - rho) * (r - rho) / (2.0 * s2)) *
                         bessel_i0_scaled(r * rho / s2);
        sum += f * (i == 0 || i == n ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0));
    }
    return std::clamp(sum * h / 3.0, 0.0, 1.0);
}

}  // namespace otf::vision
