// The image of one sphere (otforce/vision.h "Model"): a uniform disc of radius R blurred by
// a Gaussian PSF of standard deviation s, seen at distance rho from the disc centre.
#pragma once

#include <cmath>

namespace otf::vision {

// The unblurred radial shapes of the image models (otforce/vision.h "Image models").
enum class Shape {
    disc,  // 1 inside the radius
    dome   // sqrt(1 - r^2/R^2): the chord through a uniformly dyed sphere over its diameter
};

// The exact blurred shape: the shape weighted by a 2-D Gaussian (s.d. s) centred rho from
// the sphere's centre. For the disc this is 1 - Q1(rho/s, R/s), Q1 Marcum's Q function.
// Slow (a quadrature); the renderer tabulates it once per radius.
double blurred_shape_exact(Shape shape, double rho, double radius, double sigma);

// The standard normal CDF and density at u, from a table with cubic Hermite interpolation
// (error at most 1.4e-9 in the CDF and 3e-9 in the density, on a grid of 2e6 points): the
// fitter evaluates them for every pixel of every iteration, so they are inline. Each
// interval's two Hermite cubics (values and slopes at both ends: the CDF's slope is the
// pdf, the pdf's is -u pdf) are stored as monomial coefficients in x, the position within
// the interval, on one 64-byte line: a pixel reads one line and evaluates two polynomials
// by Horner's rule. (Evaluated in the Hermite basis they were 29 % of the fits'
// instructions on bulk_water.)
struct NormalAt {
    double cdf;
    double pdf;
};

namespace normal_table {
constexpr double step = 1.0 / 32.0;
constexpr double limit = 9.0;  // Phi(-9) < 1e-18
constexpr int size = static_cast<int>(2 * limit / step) + 1;  // knots
struct alignas(64) Interval {
    double cdf[4];  // c0 + c1 x + c2 x^2 + c3 x^3
    double pdf[4];
};
extern Interval intervals[size - 1];  // filled once, when the library loads
}  // namespace normal_table

inline NormalAt normal_at(double u) {
    namespace t = normal_table;
    if (u <= -t::limit) return {0.0, 0.0};
    if (u >= t::limit) return {1.0, 0.0};
    const double position = (u + t::limit) * (1.0 / t::step);
    int i = static_cast<int>(position);
    if (i > t::size - 2) i = t::size - 2;
    const double x = position - i;
    const t::Interval& c = t::intervals[i];
    return {c.cdf[0] + x * (c.cdf[1] + x * (c.cdf[2] + x * c.cdf[3])),
            c.pdf[0] + x * (c.pdf[1] + x * (c.pdf[2] + x * c.pdf[3]))};
}

// The dome's edge blurred along the radius, g(v) = E[sqrt(max(0, v - T))] with T standard
// normal, and its slope g'(v), from a table (step 1/32, cubic Hermite for g) and the
// asymptotic series sqrt(v) (1 - 1/(8 v^2)) beyond v = 40. The fitter's dome
// (vision/fit.cpp) is sqrt(s (R + rho)) / R * g((R - rho)/s): the exact chord
// sqrt((R - rho)(R + rho))/R with its singular factor sqrt(R - rho) blurred, which is where
// the blur acts; the rest varies on the scale of R.
// Inline for the fitter's pixel loop, as normal_at; prepare_dome_table() must have run
// (fit_discs calls it).
struct DomeEdge {
    double g;
    double slope;
};

namespace dome_table {
constexpr double step = 1.0 / 32.0, lo = -9.0, hi = 40.0;
constexpr int size = static_cast<int>((hi - lo) / step) + 1;
extern double g[size];  // filled by prepare_dome_table()
extern double slope[size];
}  // namespace dome_table
void prepare_dome_table();  // once per process; thread-safe

inline DomeEdge dome_edge(double v) {
    namespace t = dome_table;
    if (v <= t::lo) return {0.0, 0.0};
    if (v >= t::hi) {
        const double inv2 = 1.0 / (v * v), root = std::sqrt(v);
        return {root * (1.0 - inv2 / 8.0), 0.5 / root * (1.0 + 3.0 * inv2 / 8.0)};
    }
    const double position = (v - t::lo) * (1.0 / t::step);
    int i = static_cast<int>(position);
    if (i > t::size - 2) i = t::size - 2;
    const double x = position - i, h = t::step;
    const double h00 = (1 + 2 * x) * (1 - x) * (1 - x), h10 = x * (1 - x) * (1 - x);
    const double h01 = x * x * (3 - 2 * x), h11 = x * x * (x - 1);
    return {h00 * t::g[i] + h10 * h * t::slope[i] + h01 * t::g[i + 1] + h11 * h * t::slope[i + 1],
            t::slope[i] + x * (t::slope[i + 1] - t::slope[i])};
}

// The fitter's blurred disc (vision/fit.cpp): the straight-edge profile Phi((R - rho)/s)
// with the first-order curvature correction, Phi(u) with u = (R - rho)/s - s/(2R).
// Derivation: near the edge, a point at lateral offset t from the radial line is inside the
// disc when its radial offset is below (R - rho) - t^2/(2R); averaging over t ~ N(0, s^2)
// shifts the edge inward by s^2/(2R). The error left is O((s/R)^2) of the edge width, under
// 0.01 px for R/s >= 5 (tests/unit/test_vision.c, noiseless_fit_is_exact); without the
// correction the radius comes out 0.07 px small at R = 8.3, s = 1.

}  // namespace otf::vision
