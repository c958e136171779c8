#include "calibration/psd_model.hpp"

#include <cmath>

#include "physics/hydrodynamics.hpp"

namespace otf::calibration {

namespace {

constexpr double pi = 3.14159265358979323846;

// 2 (x - 1 + e^-x) / x^2: the variance of an exposure average, per sigma^2 (x = lambda tau).
double blur_variance_factor(double x) {
    if (x < 1e-2) return 1.0 - x / 3.0 + x * x / 12.0 - x * x * x / 60.0 + x * x * x * x / 360.0;
    return 2.0 * (x - 1.0 + std::exp(-x)) / (x * x);
}

// 2 (cosh x - 1) / x^2 = (sinh(x/2) / (x/2))^2: the lagged covariance factor.
double blur_covariance_factor(double x) {
    if (x < 1e-8) return 1.0;
    const double r = std::sinh(0.5 * x) / (0.5 * x);
    return r * r;
}

// The exact spectrum of x sampled every dt = 1/fs from an OU process with corner f_c and
// diffusion D (variance sigma^2 = D / (2 pi f_c)), each sample the average over an exposure
// tau <= dt (tau = 0: point sampling). With lambda = 2 pi f_c and c = exp(-lambda dt) the
// covariances are C_0 = sigma^2 B0(lambda tau) and C_m = sigma^2 B1(lambda tau) c^m, so
//   P(f) = dt [C_0 + 2 sigma^2 B1 (c cos(theta) - c^2) / (1 - 2 c cos(theta) + c^2)],
// theta = 2 pi f / fs. For tau = 0 it is dt sigma^2 (1 - c^2) / (1 - 2c cos(theta) + c^2),
// the aliased Lorentzian D / (2 pi^2 (f_c^2 + f^2)) summed over its images f + n fs
// (Berg-Sorensen and Flyvbjerg 2004, eq. 20); the exposure terms are Wong and Halvorsen
// (2006). at(cos theta) is the per-frequency part, so a fit evaluates the constants once.
struct OuSpectrum {
    OuSpectrum(double corner_hz, double diffusion, double sample_rate_hz, double exposure_s) {
        const double dt = 1.0 / sample_rate_hz, lambda = 2.0 * pi * corner_hz;
        const double x = lambda * exposure_s;
        c = std::exp(-lambda * dt);
        const double scale = dt * diffusion / lambda;  // dt sigma^2
        zero_lag = scale * blur_variance_factor(x);
        lagged = 2.0 * scale * blur_covariance_factor(x);
    }
    // At every frequency at once, as an Eigen expression (vectorised).
    auto at(const Eigen::ArrayXd& cos_theta) const {
        return zero_lag + lagged * (c * cos_theta - c * c) / (1.0 - 2.0 * c * cos_theta + c * c);
    }
    double c, zero_lag, lagged;
};

// The photodiode passes alpha of the signal at once and the rest through a first-order
// low-pass at f_d (Berg-Sorensen, Oddershede, Florin and Flyvbjerg 2003):
// H = alpha + (1 - alpha) / (1 + i f/f_d), so |H|^2 = alpha^2 + (1 - alpha^2) / (1 + (f/f_d)^2).
double diode_gain(double f2, double diode_hz, double alpha) {
    return alpha * alpha + (1.0 - alpha * alpha) / (1.0 + f2 / (diode_hz * diode_hz));
}

// The filtered Lorentzian splits into partial fractions in f^2 (a = f_c^2, b = f_d^2):
//   (b + alpha^2 f^2) / ((a + f^2)(b + f^2)) = A / (a + f^2) + B / (b + f^2),
//   A = (b - alpha^2 a) / (b - a),  B = (alpha^2 - 1) b / (b - a),
// two Lorentzians, each of which aliases exactly as above; so the point-sampled diode
// spectrum is exact too (physics.md section 6). f_d = f_c is a removable singularity: f_d
// is moved off it by a relative 1e-6, far below any error of the fit.
struct DiodeSpectrum {
    DiodeSpectrum(const PsdParameters& p, double sample_rate_hz)
        : bead(p.corner_hz, p.diffusion, sample_rate_hz, 0.0),
          filter(separated(p.corner_hz, p.diode_hz), p.diffusion, sample_rate_hz, 0.0) {
        const double a = p.corner_hz * p.corner_hz;
        const double fd = separated(p.corner_hz, p.diode_hz), b = fd * fd;
        const double alpha2 = p.alpha * p.alpha;
        weight_bead = (b - alpha2 * a) / (b - a);
        weight_filter = (alpha2 - 1.0) * b / (b - a);
    }
    static double separated(double corner_hz, double diode_hz) {
        return std::fabs(diode_hz / corner_hz - 1.0) < 1e-6 ? diode_hz * (1.0 + 2e-6) : diode_hz;
    }
    auto at(const Eigen::ArrayXd& cos_theta) const {
        return weight_bead * bead.at(cos_theta) + weight_filter * filter.at(cos_theta);
    }
    OuSpectrum bead, filter;
    double weight_bead, weight_filter;
};

}  // namespace

SpectrumModel::SpectrumModel(const otf_psd_options& o, double sample_rate_hz,
                             std::vector<double> frequency_hz)
    : detector_(o.detector), sample_rate_hz_(sample_rate_hz), exposure_s_(o.camera_exposure_s),
      hydrodynamic_(o.hydrodynamic == 1) {
    cos_theta_.resize(static_cast<Eigen::Index>(frequency_hz.size()));
    for (std::size_t k = 0; k < frequency_hz.size(); ++k)
        cos_theta_[static_cast<Eigen::Index>(k)] = std::cos(2.0 * pi * frequency_hz[k] / sample_rate_hz);
    if (!hydrodynamic_) return;
    // Berg-Sorensen and Flyvbjerg (2004), eq. 28, for a sphere in bulk:
    //   P(f) = D / (2 pi^2) (1 + w) / ((f_c - f w - f^2 / f_m)^2 + (f + f w)^2),
    //   w = sqrt(f / f_nu), f_nu = eta / (pi rho_fluid r^2), f_m = gamma0 / (2 pi m*),
    //   m* = m_bead + m_fluid / 2 (the entrained fluid). SI units inside.
    const double eta = o.viscosity_pa_s > 0 ? o.viscosity_pa_s
                                            : physics::water_viscosity_pa_s(o.temperature_c);
    const double r_m = o.radius_um * 1e-6;
    const double f_nu = eta / (pi * o.fluid_density_kg_m3 * r_m * r_m);
    const double mass = pi * r_m * r_m * r_m *
                        (4.0 / 3.0 * o.bead_density_kg_m3 + 2.0 / 3.0 * o.fluid_density_kg_m3);
    const double f_m = 6.0 * pi * eta * r_m / (2.0 * pi * mass);
    // Aliasing: the images f + n fs. Near images are summed exactly; beyond |n| = 32,
    // f_c is negligible against |f + n fs| (to (f_c / 32 fs)^2) and the sum, out to |n| =
    // 512 where the terms fall as n^-3.5, is computed once. Each image passes the diode's
    // filter at its own frequency; for the far ones, f >> f_d, the filter is
    // alpha^2 + (1 - alpha^2) f_d^2 / f^2, hence the second tail.
    constexpr int near = 32, far = 512;
    terms_ = 2 * near + 1;
    auto parts = [&](double f, double& numerator, double& g, double& h) {
        const double w = std::sqrt(f / f_nu);
        numerator = 1.0 + w;
        g = f * w + f * f / f_m;
        h = f + f * w;
    };
    for (double f : frequency_hz) {
        for (int n = -near; n <= near; ++n) {
            const double image = std::fabs(f + n * sample_rate_hz);
            double numerator, g, h;
            parts(image, numerator, g, h);
            numerator_.push_back(numerator);
            g_.push_back(g);
            h_.push_back(h);
            image_f2_.push_back(image * image);
        }
        double tail = 0, tail_over_f2 = 0;
        for (int n = near + 1; n <= far; ++n) {
            for (int sign : {-1, 1}) {
                const double image = std::fabs(f + sign * n * sample_rate_hz);
                double numerator, g, h;
                parts(image, numerator, g, h);
                const double term = numerator / (g * g + h * h);
                tail += term;
                tail_over_f2 += term / (image * image);
            }
        }
        tail_.push_back(tail);
        tail_over_f2_.push_back(tail_over_f2);
    }
}

void SpectrumModel::evaluate(const PsdParameters& p, std::vector<double>& power) const {
    const std::size_t count = static_cast<std::size_t>(cos_theta_.size());
    power.resize(count);
    const bool diode = detector_ == OTF_PSD_DETECTOR_DIODE;
    if (!hydrodynamic_) {
        Eigen::Map<Eigen::ArrayXd> out(power.data(), cos_theta_.size());
        if (diode) out = DiodeSpectrum(p, sample_rate_hz_).at(cos_theta_);
        else out = OuSpectrum(p.corner_hz, p.diffusion, sample_rate_hz_, exposure_s_).at(cos_theta_);
        out += p.noise;  // white in the samples: no filter, no exposure, no aliasing to sum
        return;
    }
    const double scale = p.diffusion / (2.0 * pi * pi);
    const double alpha2 = diode ? p.alpha * p.alpha : 1.0;
    const double fd2 = p.diode_hz * p.diode_hz;
    for (std::size_t k = 0; k < count; ++k) {
        double sum = diode ? alpha2 * tail_[k] + (1.0 - alpha2) * fd2 * tail_over_f2_[k] : tail_[k];
        for (std::size_t i = k * terms_; i < (k + 1) * terms_; ++i) {
            const double a = p.corner_hz - g_[i];
            const double term = numerator_[i] / (a * a + h_[i] * h_[i]);
            sum += diode ? term * diode_gain(image_f2_[i], p.diode_hz, p.alpha) : term;
        }
        power[k] = scale * sum + p.noise;
    }
}

double SpectrumModel::detector_gain(const PsdParameters& p, double f) const {
    if (detector_ == OTF_PSD_DETECTOR_DIODE) return diode_gain(f * f, p.diode_hz, p.alpha);
    if (exposure_s_ > 0.0) {  // the mean of a sinusoid over the exposure: sinc(pi f tau)
        const double x = pi * f * exposure_s_;
        const double sinc = x < 1e-8 ? 1.0 : std::sin(x) / x;
        return sinc * sinc;
    }
    return 1.0;
}

}  // namespace otf::calibration
