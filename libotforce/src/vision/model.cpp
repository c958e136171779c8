#include "vision/model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>

#include "core/constants.hpp"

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
Interval intervals[size - 1];
namespace {
// The cubic Hermite interpolant of values f0, f1 and slopes (per unit u) m0, m1 on an
// interval of width step, in monomial form in x = (u - u0) / step.
void hermite(double f0, double f1, double m0, double m1, double* c) {
    const double d0 = step * m0, d1 = step * m1;
    c[0] = f0;
    c[1] = d0;
    c[2] = 3.0 * (f1 - f0) - 2.0 * d0 - d1;
    c[3] = 2.0 * (f0 - f1) + d0 + d1;
}
const bool filled = [] {
    auto cdf = [](double u) { return 0.5 * std::erfc(-u / std::sqrt(2.0)); };
    auto pdf = [](double u) { return std::exp(-0.5 * u * u) / std::sqrt(2.0 * constants::pi); };
    for (int i = 0; i + 1 < size; ++i) {
        const double u0 = -limit + i * step, u1 = u0 + step;
        hermite(cdf(u0), cdf(u1), pdf(u0), pdf(u1), intervals[i].cdf);
        hermite(pdf(u0), pdf(u1), -u0 * pdf(u0), -u1 * pdf(u1), intervals[i].pdf);
    }
    return true;
}();
}  // namespace
}  // namespace normal_table

double blurred_shape_exact(Shape shape, double rho, double radius, double sigma) {
    // P(rho) = integral over 0 <= r <= R of h(r) (r/s^2) exp(-(r - rho)^2 / 2s^2)
    // I0e(r rho/s^2), the radial integral of the Gaussian about the point (the angular
    // integral of the 2-D Gaussian is the Bessel function I0); outside rho +- 9 s it is < 1e-18.
    const double s2 = sigma * sigma;
    const double lo = std::max(0.0, rho - 9.0 * sigma);
    const double hi = std::min(radius, rho + 9.0 * sigma);
    if (hi <= lo) return 0.0;  // the disc lies wholly outside the Gaussian's reach
    if (shape == Shape::disc && rho + 9.0 * sigma <= radius) return 1.0;  // wholly inside
    const int n = 120;  // Simpson intervals, even: 0.15 s apart at most
    const double h = (hi - lo) / n;
    double sum = 0.0;
    for (int i = 0; i <= n; ++i) {
        const double r = lo + i * h;
        double f = (r / s2) * std::exp(-(r - rho) * (r - rho) / (2.0 * s2)) *
                   bessel_i0_scaled(r * rho / s2);
        if (shape == Shape::dome) f *= std::sqrt(std::max(0.0, 1.0 - (r / radius) * (r / radius)));
        sum += f * (i == 0 || i == n ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0));
    }
    return std::clamp(sum * h / 3.0, 0.0, 1.0);
}

namespace dome_table {
double g[size];
double slope[size];
}  // namespace dome_table

// g(v) and g'(v) with w = y^2 in g = integral of sqrt(w) phi(v - w) dw: the integrands
// 2 y^2 phi(v - y^2) and -2 y^2 (v - y^2) phi(v - y^2) are smooth, so Simpson converges.
// Filled by the first dome fit or dome profile, not when the library loads: 59 million
// instructions (10 ms) that a calibration tool, which never fits a disc, paid at every
// start (two thirds of `otf-calibrate --version`), and a camera of discs never needs.
void prepare_dome_table() {
    static std::once_flag once;
    std::call_once(once, [] {
        for (int i = 0; i < dome_table::size; ++i) {
            const double v = dome_table::lo + i * dome_table::step, top = std::sqrt(v + 9.0);
            const int n = 400;
            const double h = top / n;
            double sum_g = 0.0, sum_slope = 0.0;
            for (int k = 0; k <= n; ++k) {
                const double y = k * h, x = v - y * y;
                const double phi = std::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI);
                const double weight = k == 0 || k == n ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
                sum_g += weight * 2.0 * y * y * phi;
                sum_slope -= weight * 2.0 * y * y * x * phi;
            }
            dome_table::g[i] = sum_g * h / 3.0;
            dome_table::slope[i] = sum_slope * h / 3.0;
        }
    });
}

}  // namespace otf::vision
