#include "calibration/psd.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <mutex>
#include <numeric>
#include <new>
#include <string>

#include <Eigen/Dense>
#include <fftw3.h>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "fit/minimize.hpp"
#include "fit/quality.hpp"
#include "physics/hydrodynamics.hpp"
#include "trap/trap_model.hpp"

namespace otf::calibration {

namespace {

using constants::pi;

// One real-to-complex FFTW plan of length n with its buffers. FFTW's planner is not
// thread-safe (execution is), so planning and destroying take one lock; FFTW_ESTIMATE
// plans in microseconds without touching the data.
class RealTransform {
public:
    explicit RealTransform(std::size_t n)
        : n_(n), in_(fftw_alloc_real(n)), out_(fftw_alloc_complex(n / 2 + 1)) {
        if (in_ == nullptr || out_ == nullptr) {
            release();
            throw std::bad_alloc();
        }
        const std::lock_guard<std::mutex> lock(planner());
        plan_ = fftw_plan_dft_r2c_1d(static_cast<int>(n), in_, out_, FFTW_ESTIMATE | FFTW_PRESERVE_INPUT);
        if (plan_ == nullptr) {
            release();
            throw Error(OTF_E_INTERNAL, "FFTW could not plan a transform of " + std::to_string(n));
        }
    }
    ~RealTransform() { release(); }
    RealTransform(const RealTransform&) = delete;
    RealTransform& operator=(const RealTransform&) = delete;

    // The transform of n samples starting at x; valid until the next run(). Input of the
    // plan's alignment is transformed where it lies (an r2c plan leaves its input intact),
    // other input is copied into the plan's own buffer first.
    const fftw_complex* run(const double* x) {
        if (fftw_alignment_of(const_cast<double*>(x)) == fftw_alignment_of(in_)) {
            fftw_execute_dft_r2c(plan_, const_cast<double*>(x), out_);
        } else {
            std::copy(x, x + n_, in_);
            fftw_execute(plan_);
        }
        return out_;
    }

private:
    static std::mutex& planner() {
        static std::mutex mutex;
        return mutex;
    }
    void release() {
        if (plan_ != nullptr) {
            const std::lock_guard<std::mutex> lock(planner());
            fftw_destroy_plan(plan_);
        }
        fftw_free(in_);
        fftw_free(out_);
    }
    std::size_t n_;
    double* in_;
    fftw_complex* out_;
    fftw_plan plan_ = nullptr;
};

std::string number(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", value);
    return text;
}

void validate(const otf_psd_options& o, double sample_rate_hz) {
    require_positive("sample_rate_hz", sample_rate_hz);
    require_positive("radius_um", o.radius_um);
    require_finite("temperature_c", o.temperature_c);
    require_non_negative("height_um", o.height_um);
    require_non_negative("camera_exposure_s", o.camera_exposure_s);
    if (o.camera_exposure_s > 1.0 / sample_rate_hz * (1.0 + 1e-12))
        throw Error(OTF_E_DOMAIN, "camera_exposure_s (" + number(o.camera_exposure_s) +
                                      ") is longer than the frame interval 1/sample_rate_hz (" +
                                      number(1.0 / sample_rate_hz) + ")");
    require_non_negative("fit_min_hz", o.fit_min_hz);
    require_non_negative("fit_max_hz", o.fit_max_hz);
    const double nyquist = 0.5 * sample_rate_hz;
    if (o.fit_max_hz > nyquist)
        throw Error(OTF_E_DOMAIN, "fit_max_hz (" + number(o.fit_max_hz) + ") is above the Nyquist "
                                  "frequency sample_rate_hz / 2 = " + number(nyquist));
    if (o.fit_min_hz >= nyquist)
        throw Error(OTF_E_DOMAIN, "fit_min_hz (" + number(o.fit_min_hz) + ") is not below the "
                                  "Nyquist frequency " + number(nyquist));
    if (o.fit_max_hz > 0.0 && !(o.fit_max_hz > o.fit_min_hz))
        throw Error(OTF_E_DOMAIN, "fit_max_hz must exceed fit_min_hz");
    if (o.hydrodynamic != 0 && o.hydrodynamic != 1)
        throw Error(OTF_E_INVALID_ARG, "hydrodynamic is " + std::to_string(o.hydrodynamic) +
                                           "; it must be 0 or 1");
    if (o.detector != OTF_PSD_DETECTOR_NONE && o.detector != OTF_PSD_DETECTOR_DIODE &&
        o.detector != OTF_PSD_DETECTOR_CAMERA)
        throw Error(OTF_E_INVALID_ARG, "detector is " + std::to_string(o.detector) +
                                           "; it must be an otf_psd_detector");
    if (o.units != OTF_PSD_UNITS_UM && o.units != OTF_PSD_UNITS_NM && o.units != OTF_PSD_UNITS_VOLTS)
        throw Error(OTF_E_INVALID_ARG, "units is " + std::to_string(o.units) +
                                           "; it must be an otf_psd_units");
    if (o.detector == OTF_PSD_DETECTOR_CAMERA && !(o.camera_exposure_s > 0.0))
        throw Error(OTF_E_DOMAIN, "the camera detector needs camera_exposure_s > 0");
    if (o.detector == OTF_PSD_DETECTOR_DIODE) {
        if (o.camera_exposure_s > 0.0)
            throw Error(OTF_E_DOMAIN, "a photodiode has no exposure: camera_exposure_s must be 0 "
                                      "with the diode detector");
        require_non_negative("diode_frequency_hz", o.diode_frequency_hz);
        if (o.diode_alpha_fixed != 0 && o.diode_alpha_fixed != 1)
            throw Error(OTF_E_INVALID_ARG, "diode_alpha_fixed is " +
                                               std::to_string(o.diode_alpha_fixed) + "; it must be 0 or 1");
        if (o.diode_alpha_fixed == 1 &&
            !(require_finite("diode_alpha", o.diode_alpha) >= 0.0 && o.diode_alpha <= 1.0))
            throw Error(OTF_E_DOMAIN, "diode_alpha is " + number(o.diode_alpha) + "; it must lie in [0, 1]");
    }
    require_non_negative("viscosity_pa_s", o.viscosity_pa_s);
    if (o.noise_floor != 0 && o.noise_floor != 1)
        throw Error(OTF_E_INVALID_ARG, "noise_floor is " + std::to_string(o.noise_floor) + "; it must be 0 or 1");
    if (o.hydrodynamic == 1) {
        require_positive("bead_density_kg_m3", o.bead_density_kg_m3);
        require_positive("fluid_density_kg_m3", o.fluid_density_kg_m3);
        if (o.camera_exposure_s > 0.0 || o.height_um > 0.0)
            throw Error(OTF_E_DOMAIN, "the hydrodynamic correction is modelled for point-sampled "
                                      "data in bulk: camera_exposure_s and height_um must be 0");
    }
}

// Four blocks at the least: the likelihood of gamma-distributed averages holds for any
// count, but fewer than four leave each spectral point almost as noisy as one periodogram.
constexpr std::size_t min_block_length = 64, min_blocks = 4;

// The longest power of two that still leaves 32 blocks to average (4 at the least), up to
// 65536 samples: finer frequency steps than fs / 65536 resolve nothing a trap has.
std::size_t auto_block_length(std::size_t count) {
    if (count / min_block_length < min_blocks)
        throw Error(OTF_E_DOMAIN, "count is " + std::to_string(count) +
                                      "; a power-spectrum calibration needs at least " +
                                      std::to_string(min_blocks * min_block_length) + " samples");
    std::size_t length = min_block_length;
    while (length * 2 <= count / 32 && length < 65536) length *= 2;
    return length;
}

void check_block_length(std::size_t length, std::size_t count) {
    if (length < min_block_length || count / length < min_blocks)
        throw Error(OTF_E_DOMAIN, "block_length " + std::to_string(length) + " with " +
                                      std::to_string(count) +
                                      " samples: blocks need at least 64 samples and the trace at "
                                      "least 4 blocks, so block_length may be at most " +
                                      std::to_string(count / min_blocks));
}

// Positions in nm are fitted in um: the spectrum scales by the square of this.
double unit_scale(const otf_psd_options& o) { return o.units == OTF_PSD_UNITS_NM ? 1e-3 : 1.0; }

double viscosity_of(const otf_psd_options& o) {
    return o.viscosity_pa_s > 0.0 ? o.viscosity_pa_s : physics::water_viscosity_pa_s(o.temperature_c);
}

Eigen::Map<const Eigen::ArrayXd> as_array(const double* x, std::size_t count) {
    return Eigen::Map<const Eigen::ArrayXd>(x, static_cast<Eigen::Index>(count));
}

void require_finite_trace(const char* name, const double* x, std::size_t count,
                          std::size_t offset = 0) {
    // x - x is 0 for every finite x and NaN for an infinity or a NaN: one vectorised pass,
    // and the search for the culprit only when there is one.
    const auto trace = as_array(x, count);
    if (std::isfinite((trace - trace).sum())) return;
    for (std::size_t i = 0; i < count; ++i)
        if (!std::isfinite(x[i]))
            throw Error(OTF_E_INVALID_ARG, std::string(name) + "[" + std::to_string(offset + i) +
                                               "] is not finite");
}

// Variance and lag-1 correlation of the trace (in the fit's unit): the fit's start.
struct TraceMoments {
    double variance, lag1_correlation;
};

// The trace's finiteness and the sums behind its moments, gathered chunk by chunk while
// each chunk is in cache for its transform: one pass over the trace in all. The sums are
// taken about the first sample, so an offset costs no precision.
class TraceSums {
public:
    TraceSums(const char* name, const double* x, std::size_t count)
        : name_(name), x_(x), count_(count) {}

    // The next n samples, continuing the last call's.
    void add(const double* chunk, std::size_t n) {
        if (n == 0) return;
        if (added_ == 0) shift_ = chunk[0];
        const auto y = as_array(chunk, n) - shift_;
        const Eigen::Index m = static_cast<Eigen::Index>(n);
        const double squares = y.square().sum();
        // Finite unless a sample is infinite or NaN (or so large that it overflows).
        if (!std::isfinite(squares)) require_finite_trace(name_, chunk, n, added_);
        sum_ += y.sum();
        sum2_ += squares;
        lag_ += (y.head(m - 1) * y.tail(m - 1)).sum() + (added_ > 0 ? last_ * (chunk[0] - shift_) : 0.0);
        last_ = chunk[n - 1] - shift_;
        added_ += n;
    }

    // About the mean u of y = x - x_0 (y_0 = 0): sum (y - u)^2 = S2 - u S1 and
    // sum (y_i - u)(y_i+1 - u) = L - u (2 S1 - y_last) + (N - 1) u^2.
    TraceMoments moments(double scale) const {
        const double n = static_cast<double>(added_), mean = sum_ / n;
        const double var = sum2_ - mean * sum_;
        const double lag1 = lag_ - mean * (2.0 * sum_ - last_) + (n - 1.0) * mean * mean;
        // Values like 1e-300 that differ have a variance that underflows: they are not
        // constant, but no spectrum of them can be computed (the periodogram underflows too).
        if (!(var > 0.0) || !std::isnormal(var)) {
            const auto [lo, hi] = std::minmax_element(x_, x_ + count_);
            throw Error(OTF_E_DOMAIN, *lo == *hi ? "the trace is constant; there is no spectrum to fit"
                                                 : "the trace's variance underflows double precision "
                                                   "(its values differ by about 1e-154 or less); "
                                                   "rescale it");
        }
        return {var / (n - 1.0) * scale * scale, lag1 / var};
    }

private:
    const char* name_;
    const double* x_;
    std::size_t count_, added_ = 0;
    double shift_ = 0, sum_ = 0, sum2_ = 0, lag_ = 0, last_ = 0;
};

// The averaged periodogram of x; sums receives every sample, the last
// count % block_length as well.
Spectrum periodogram(const double* x, std::size_t count, std::size_t block_length,
                     double sample_rate_hz, double power_scale, TraceSums* sums) {
    Spectrum s;
    s.block_length = block_length;
    s.block_count = count / block_length;
    const std::size_t n = block_length, bins = n / 2 - 1;
    // The squares of the real and the imaginary parts of bins 1 .. n/2 - 1, summed over
    // the blocks as one contiguous array, and paired up at the end.
    const Eigen::Index parts = static_cast<Eigen::Index>(2 * bins);
    Eigen::ArrayXd squares = Eigen::ArrayXd::Zero(parts);
    RealTransform fft(n);
    for (std::size_t b = 0; b < s.block_count; ++b) {
        sums->add(x + b * n, n);
        const fftw_complex* transform = fft.run(x + b * n);
        squares += Eigen::Map<const Eigen::ArrayXd>(&transform[1][0], parts).square();
    }
    const Eigen::Map<const Eigen::ArrayXXd> re_im(squares.data(), 2, static_cast<Eigen::Index>(bins));
    const Eigen::ArrayXd power = re_im.colwise().sum().transpose();
    sums->add(x + s.block_count * n, count - s.block_count * n);
    // Periodogram dt/N |X_k|^2 per block: a two-sided density whose sum over all k times
    // fs/N is the block's variance. The block mean only reaches k = 0, which is not used.
    const double norm = power_scale / (sample_rate_hz * static_cast<double>(n) * s.block_count);
    s.power.resize(bins);
    Eigen::Map<Eigen::ArrayXd>(s.power.data(), static_cast<Eigen::Index>(bins)) = power * norm;
    s.frequency_hz.resize(bins);
    for (std::size_t k = 1; k <= bins; ++k)
        s.frequency_hz[k - 1] = static_cast<double>(k) * sample_rate_hz / static_cast<double>(n);
    return s;
}

// Which parameters the fit varies: q = (ln f_c, ln D[, ln f_diode][, alpha][, floor]),
// the floor in units of noise_scale (a power of the band), so that it is of order one and
// 0 (no floor) lies inside its bounds, where the fit and its errors are regular.
struct Layout {
    bool diode_hz = false, alpha = false, noise = false;
    double noise_scale = 1;
    int size() const { return 2 + (diode_hz ? 1 : 0) + (alpha ? 1 : 0) + (noise ? 1 : 0); }
    int diode_index() const { return 2; }
    int alpha_index() const { return diode_hz ? 3 : 2; }
    int noise_index() const { return size() - 1; }
    PsdParameters unpack(const std::vector<double>& q, PsdParameters fixed) const {
        fixed.corner_hz = std::exp(q[0]);
        fixed.diffusion = std::exp(q[1]);
        if (diode_hz) fixed.diode_hz = std::exp(q[diode_index()]);
        if (alpha) fixed.alpha = q[alpha_index()];
        if (noise) fixed.noise = q[noise_index()] * noise_scale;
        return fixed;
    }
};

// The layout of o's model; the floor's scale is the band's smallest power.
Layout layout_of(const otf_psd_options& o, const std::vector<double>& band_power) {
    Layout layout;
    layout.diode_hz = o.detector == OTF_PSD_DETECTOR_DIODE && !(o.diode_frequency_hz > 0.0);
    layout.alpha = o.detector == OTF_PSD_DETECTOR_DIODE && o.diode_alpha_fixed == 0;
    layout.noise = o.noise_floor == 1;
    layout.noise_scale = *std::min_element(band_power.begin(), band_power.end());
    return layout;
}

// The floor's start and bounds in noise_scale units: half the band's smallest power, and
// from minus that to ten times it. A floor a little below zero is what a trace without
// one gives half the time; a bound at zero would make such fits fail to converge.
void add_noise(const Layout& layout, std::vector<double>& start, fit::Bounds* bounds) {
    if (!layout.noise) return;
    start.push_back(0.5);
    if (bounds == nullptr) return;
    bounds->lower.push_back(-0.5);
    bounds->upper.push_back(10.0);
}

struct BandFit {
    PsdParameters p;
    Eigen::MatrixXd covariance;  // of q
    bool converged = false;
    double chi2 = 0;
};

// The negative log-likelihood of block-averaged periodogram values, which are
// gamma-distributed with shape M around the model: -ln L = M sum [ln P(f) + P_obs / P(f)]
// + const, here up to a constant as M sum [ln r_k + 1 / r_k] with r_k = P(f_k) / P_obs(f_k),
// in Eigen's vectorised arithmetic. r stays near 1, so the logarithm is taken of products
// of runs of 32 ratios (well inside double range) instead of point by point. A model that
// is not positive and finite everywhere has the value +inf.
class Likelihood {
public:
    Likelihood(const SpectrumModel& model, const Layout& layout, const PsdParameters& fixed,
               const std::vector<double>& p_obs, double shape)
        : model_(model), layout_(layout), fixed_(fixed), shape_(shape),
          inverse_(as_array(p_obs.data(), p_obs.size()).inverse()) {}
    double operator()(const std::vector<double>& q) const {
        model_.evaluate(layout_.unpack(q, fixed_), power_);
        ratio_ = as_array(power_.data(), power_.size()) * inverse_;
        if (!(ratio_.minCoeff() > 0.0)) return std::numeric_limits<double>::infinity();
        const Eigen::Index runs = ratio_.size() / 32, rest = ratio_.size() - 32 * runs;
        const double log_sum =
            Eigen::Map<const Eigen::ArrayXXd>(ratio_.data(), 32, runs).colwise().prod().log().sum() +
            std::log(ratio_.tail(rest).prod());
        const double value = shape_ * (log_sum + ratio_.inverse().sum());
        return std::isfinite(value) ? value : std::numeric_limits<double>::infinity();
    }

private:
    const SpectrumModel& model_;
    const Layout& layout_;
    const PsdParameters& fixed_;
    double shape_;
    Eigen::ArrayXd inverse_;
    mutable std::vector<double> power_;
    mutable Eigen::ArrayXd ratio_;
};

// A coarse copy of a band for the fit's first stage: the means of runs of `width`
// adjacent points, each gamma-distributed with shape M x width.
struct CoarseBand {
    std::vector<double> f, p;
    double width = 1;
};

CoarseBand coarsen(const std::vector<double>& f, const std::vector<double>& p, std::size_t width) {
    CoarseBand c;
    c.width = static_cast<double>(width);
    for (std::size_t k = 0; k + width <= f.size(); k += width) {
        double sf = 0, sp = 0;
        for (std::size_t j = k; j < k + width; ++j) sf += f[j], sp += p[j];
        c.f.push_back(sf / c.width);
        c.p.push_back(sp / c.width);
    }
    return c;
}

// Maximum likelihood (Likelihood) from each start in `starts`, and the errors from the
// Fisher information M sum grad(ln P) grad(ln P)^T. With several starts (the photodiode
// model), each start is first taken to a coarse minimum on `coarse` (a model of the
// binned band, when given: a fraction of the cost) and the best one polished on the whole
// band to 1e-7 in ln f_c, far below its statistical error: a start in a flat valley (a
// diode filter the data cannot see) then costs a few hundred cheap evaluations.
BandFit fit_band(const SpectrumModel& model, const Layout& layout, const PsdParameters& fixed,
                 const std::vector<double>& p_obs, double blocks,
                 const std::vector<std::vector<double>>& starts, const fit::Bounds& bounds,
                 const SpectrumModel* coarse_model = nullptr, const CoarseBand* coarse = nullptr) {
    const Likelihood nll(model, layout, fixed, p_obs, blocks);
    fit::Minimum best;
    best.value = std::numeric_limits<double>::infinity();
    best.x = starts.front();
    if (starts.size() > 1) {
        const bool binned = coarse_model != nullptr && coarse != nullptr;
        const Likelihood coarse_nll = binned ? Likelihood(*coarse_model, layout, fixed, coarse->p, blocks * coarse->width)
                                             : nll;
        for (const std::vector<double>& start : starts) {
            fit::Minimum m = fit::minimize(std::cref(coarse_nll), start, bounds, 1e-4, 1000);
            if (m.value < best.value) best = std::move(m);
        }
    }
    // The photodiode's parameters can lie in a flat valley (a filter the data barely
    // sees): the polish stops where a step gains less than 1e-6 in -ln L, a millionth of
    // a standard error's worth, instead of chasing them along it.
    best = fit::minimize(std::cref(nll), best.x, bounds, 1e-7, 4000, starts.size() > 1 ? 1e-6 : 0.0);
    BandFit out;
    out.p = layout.unpack(best.x, fixed);
    const int n = layout.size();
    // d ln P / dq_i by central differences, one column per parameter.
    Eigen::MatrixXd gradient(static_cast<Eigen::Index>(p_obs.size()), n);
    const double h = 1e-5;
    std::vector<double> up, down;
    for (int i = 0; i < n; ++i) {
        std::vector<double> q = best.x;
        q[i] += h;
        model.evaluate(layout.unpack(q, fixed), up);
        q[i] -= 2 * h;
        model.evaluate(layout.unpack(q, fixed), down);
        gradient.col(i) = (as_array(up.data(), up.size()) / as_array(down.data(), down.size()))
                              .log().matrix() / (2 * h);
    }
    const Eigen::MatrixXd info = blocks * gradient.transpose() * gradient;
    Eigen::VectorXd se;
    const bool have_errors = fit::standard_errors(se, out.covariance, info);
    if (!have_errors)
        out.covariance = Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::infinity());
    out.converged = best.converged && have_errors;
    std::vector<double> power;
    model.evaluate(out.p, power);
    out.chi2 = fit::chi_squared_of_averages(p_obs, power, blocks);
    return out;
}

// The fitted band of a spectrum: frequencies in [min, max], except `excluded` bins.
struct Band {
    std::vector<double> f, p;
};

Band select_band(const Spectrum& s, const otf_psd_options& o, double sample_rate_hz,
                 const std::vector<std::size_t>& excluded) {
    const double f_max = o.fit_max_hz > 0.0 ? o.fit_max_hz : 0.5 * sample_rate_hz;
    Band band;
    for (std::size_t k = 0; k < s.frequency_hz.size(); ++k) {
        if (s.frequency_hz[k] < o.fit_min_hz || s.frequency_hz[k] > f_max) continue;
        if (std::find(excluded.begin(), excluded.end(), k) != excluded.end()) continue;
        band.f.push_back(s.frequency_hz[k]);
        band.p.push_back(s.power[k]);
    }
    if (band.f.size() < 8)
        throw Error(OTF_E_DOMAIN, "only " + std::to_string(band.f.size()) +
                                      " spectral points lie between fit_min_hz and fit_max_hz; "
                                      "the fit needs at least 8: widen the band or use longer "
                                      "blocks (block_length)");
    if (o.hydrodynamic == 1 && band.f.size() > 32768)  // 65 images a point; 50 MB
        throw Error(OTF_E_DOMAIN, std::to_string(band.f.size()) +
                                      " spectral points are too many for the hydrodynamic model "
                                      "(at most 32768): use a shorter block_length");
    return band;
}

// The thermal fit of a band, in the order the models need: the plain (or camera) model
// from the trace's moments, then, for a photodiode, the filter's parameters from two
// starts on either side of the band's top.
BandFit fit_thermal(const otf_psd_options& o, const Band& band, double blocks,
                    const TraceMoments& m, double sample_rate_hz, double df) {
    const double rho = m.lag1_correlation;
    const double fc0 = rho > 0.01 && rho < 0.9999 ? -std::log(rho) * sample_rate_hz / (2 * pi)
                                                  : 0.25 * sample_rate_hz;
    const double d0 = m.variance * 2 * pi * fc0;
    const fit::Bounds plain_bounds{{std::log(0.01 * df), std::log(d0) - std::log(1e4)},
                                   {std::log(10.0 * sample_rate_hz), std::log(d0) + std::log(1e4)}};
    otf_psd_options plain_options = o;
    if (o.detector == OTF_PSD_DETECTOR_DIODE) plain_options.detector = OTF_PSD_DETECTOR_NONE;
    const SpectrumModel plain(plain_options, sample_rate_hz, band.f);
    PsdParameters fixed;
    const Layout layout = layout_of(o, band.p);
    Layout plain_layout;
    plain_layout.noise = layout.noise;
    plain_layout.noise_scale = layout.noise_scale;
    std::vector<double> plain_start = {std::log(fc0), std::log(d0)};
    fit::Bounds bounds_with_noise = plain_bounds;
    add_noise(plain_layout, plain_start, &bounds_with_noise);
    BandFit first = fit_band(plain, plain_layout, fixed, band.p, blocks, {plain_start}, bounds_with_noise);
    if (o.detector != OTF_PSD_DETECTOR_DIODE) return first;

    fixed.diode_hz = o.diode_frequency_hz;
    fixed.alpha = o.diode_alpha;
    const SpectrumModel diode(o, sample_rate_hz, band.f);
    // The coarse stage on runs of 8 points, where the band is long enough to spare them.
    const CoarseBand coarse = coarsen(band.f, band.p, band.f.size() >= 1024 ? 8 : 1);
    const SpectrumModel coarse_model(o, sample_rate_hz, coarse.f);
    const double top = band.f.back();
    fit::Bounds bounds{{std::log(0.01 * df), std::log(first.p.diffusion) - std::log(1e4)},
                       {std::log(10.0 * sample_rate_hz), std::log(first.p.diffusion) + std::log(1e4)}};
    if (layout.diode_hz) {
        bounds.lower.push_back(std::log(df));
        bounds.upper.push_back(std::log(sample_rate_hz));
    }
    if (layout.alpha) {
        bounds.lower.push_back(0.0);
        bounds.upper.push_back(1.0);
    }
    std::vector<double> unused;
    add_noise(layout, unused, &bounds);
    std::vector<std::vector<double>> starts;
    for (double diode_start : {0.5 * top, 2.0 * top}) {
        std::vector<double> q = {std::log(first.p.corner_hz), std::log(first.p.diffusion)};
        if (layout.diode_hz) q.push_back(std::log(std::min(diode_start, 0.9 * sample_rate_hz)));
        if (layout.alpha) q.push_back(0.4);
        if (layout.noise) q.push_back(first.p.noise / layout.noise_scale);
        starts.push_back(q);
        if (!layout.diode_hz) break;  // one start suffices with f_diode fixed
    }
    return fit_band(diode, layout, fixed, band.p, blocks, starts, bounds, &coarse_model, &coarse);
}

// The trace's thermal variance as the bead moved: a fitted white floor (its variance is
// the density times f_s) and `drive_variance` (an active calibration's spike, as
// measured) are taken out, and what a photodiode's filter or a camera's exposure average
// hides is restored by the ratio of the unfiltered to the filtered model's power summed
// over the spectrum.
double restored_variance(const otf_psd_options& o, const BandFit& fit, const Spectrum& s,
                         double sample_rate_hz, const TraceMoments& m, double drive_variance = 0.0) {
    const double variance = m.variance - drive_variance - fit.p.noise * sample_rate_hz;
    if (o.detector != OTF_PSD_DETECTOR_DIODE && !(o.camera_exposure_s > 0.0)) return variance;
    otf_psd_options unfiltered_options = o;
    unfiltered_options.detector = OTF_PSD_DETECTOR_NONE;
    unfiltered_options.camera_exposure_s = 0.0;
    PsdParameters bead = fit.p;
    bead.noise = 0.0;
    std::vector<double> filtered, unfiltered;
    SpectrumModel(o, sample_rate_hz, s.frequency_hz).evaluate(bead, filtered);
    SpectrumModel(unfiltered_options, sample_rate_hz, s.frequency_hz).evaluate(bead, unfiltered);
    return variance * std::accumulate(unfiltered.begin(), unfiltered.end(), 0.0) /
           std::accumulate(filtered.begin(), filtered.end(), 0.0);
}

// Everything of the result that follows from a thermal fit: the parameters, their errors,
// fit quality, and the bead's physics through gamma.
otf_psd_result describe(const otf_psd_options& o, const BandFit& fit, const Band& band,
                        const Spectrum& s, double sample_rate_hz, const TraceMoments& m,
                        std::size_t count) {
    const Layout layout = layout_of(o, band.p);
    auto sd = [&](int i) { return std::sqrt(fit.covariance(i, i)); };
    const double viscosity = viscosity_of(o);
    const double kT = trap::thermal_energy_pN_um(o.temperature_c);
    const double wall = o.height_um == 0.0 ? 1.0 : physics::faxen_parallel(o.radius_um, o.height_um);
    const double gamma = physics::stokes_drag_pN_s_per_um(o.radius_um, viscosity) * wall;

    otf_psd_result r{};
    r.struct_size = sizeof r;
    r.converged = fit.converged ? 1 : 0;
    r.block_count = static_cast<std::int32_t>(std::min<std::size_t>(s.block_count, INT32_MAX));
    r.fit_point_count = static_cast<std::int32_t>(band.f.size());
    r.block_length = static_cast<std::int32_t>(std::min<std::size_t>(s.block_length, INT32_MAX));
    r.detector = o.detector == OTF_PSD_DETECTOR_NONE && o.camera_exposure_s > 0.0
                     ? OTF_PSD_DETECTOR_CAMERA : o.detector;
    r.units = o.units;
    r.viscosity_pa_s = viscosity;
    r.corner_frequency_hz = fit.p.corner_hz;
    r.corner_frequency_err_hz = fit.p.corner_hz * sd(0);
    r.drag_pN_s_per_um = gamma;
    r.diffusion_expected_um2_per_s = kT / gamma;  // Einstein
    r.stiffness_pN_per_um = 2 * pi * gamma * fit.p.corner_hz;  // f_c = kappa / (2 pi gamma)
    r.stiffness_err_pN_per_um = 2 * pi * gamma * r.corner_frequency_err_hz;
    if (o.detector == OTF_PSD_DETECTOR_DIODE) {
        r.diode_frequency_hz = fit.p.diode_hz;
        r.diode_frequency_err_hz = layout.diode_hz ? fit.p.diode_hz * sd(layout.diode_index()) : 0.0;
        r.diode_alpha = fit.p.alpha;
        r.diode_alpha_err = layout.alpha ? sd(layout.alpha_index()) : 0.0;
    }
    if (layout.noise) {
        r.noise_floor_per_hz = fit.p.noise;
        r.noise_floor_err_per_hz = layout.noise_scale * sd(layout.noise_index());
    }
    // Equipartition (physics.md section 6): kappa = kT / <x^2>. The sample variance of an
    // AR(1) series with coefficient c has relative variance (2 / N) (1 + c^2) / (1 - c^2).
    const double variance = restored_variance(o, fit, s, sample_rate_hz, m);
    const double c = std::exp(-2 * pi * fit.p.corner_hz / sample_rate_hz);
    const double equipartition_relative_err =
        std::sqrt(2.0 / static_cast<double>(count) * (1 + c * c) / (1 - c * c));
    if (o.units == OTF_PSD_UNITS_VOLTS) {
        // Rd = sqrt(D_Einstein / D_V); ln Rf = ln Rd + ln kappa = const - ln D_V / 2 + ln f_c.
        r.diffusion_V2_per_s = fit.p.diffusion;
        r.diffusion_err_V2_per_s = fit.p.diffusion * sd(1);
        const double rd = std::sqrt(r.diffusion_expected_um2_per_s / fit.p.diffusion);
        r.displacement_sensitivity_um_per_V = rd;
        r.displacement_sensitivity_err_um_per_V = 0.5 * rd * sd(1);
        r.force_sensitivity_pN_per_V = rd * r.stiffness_pN_per_um;
        r.force_sensitivity_err_pN_per_V =
            r.force_sensitivity_pN_per_V *
            std::sqrt(std::max(0.0, 0.25 * fit.covariance(1, 1) + fit.covariance(0, 0) -
                                        fit.covariance(0, 1)));
        r.diffusion_um2_per_s = rd * rd * fit.p.diffusion;
        r.diffusion_err_um2_per_s = 0.0;  // Einstein's by construction: nothing measured
        r.equipartition_stiffness_pN_per_um = kT / (rd * rd * variance);
    } else {
        r.diffusion_um2_per_s = fit.p.diffusion;
        r.diffusion_err_um2_per_s = fit.p.diffusion * sd(1);
        r.equipartition_stiffness_pN_per_um = kT / variance;
    }
    r.equipartition_stiffness_err_pN_per_um =
        r.equipartition_stiffness_pN_per_um * equipartition_relative_err;

    // Fit quality as pylake reports it (power_spectrum_calibration.py: chi^2 of the
    // averages against the model, backing = chi2.sf(chi^2, points - parameters)).
    const int dof = static_cast<int>(band.f.size()) - layout.size();
    r.chi2_per_dof = fit.chi2 / dof;
    r.backing_percent = 100.0 * fit::chi_squared_upper_tail(fit.chi2, dof);
    r.fit_min_hz = band.f.front();
    r.fit_max_hz = band.f.back();
    return r;
}

// The gates of otf_psd_quality; `passive_um` applies the Einstein checks.
void judge(otf_psd_result& r, bool einstein_checks) {
    int q = 0;
    if (!(r.corner_frequency_hz >= r.fit_min_hz && r.corner_frequency_hz <= r.fit_max_hz))
        q |= OTF_PSD_CORNER_OUTSIDE_BAND;
    if (!(r.corner_frequency_err_hz <= 0.5 * r.corner_frequency_hz)) q |= OTF_PSD_CORNER_UNDETERMINED;
    if (!(r.chi2_per_dof <= 3.0)) q |= OTF_PSD_MODEL_MISFIT;
    if (!(r.backing_percent >= 1.0)) q |= OTF_PSD_LOW_BACKING;
    if (einstein_checks) {
        const double ratio = r.diffusion_um2_per_s / r.diffusion_expected_um2_per_s;
        if (!(ratio >= 0.5 && ratio <= 2.0)) q |= OTF_PSD_DIFFUSION_IMPLAUSIBLE;
        if (!(std::fabs(ratio - 1.0) <= 0.2)) q |= OTF_PSD_DIFFUSION_OFF;
    }
    r.quality = q;
    const int gates = OTF_PSD_CORNER_OUTSIDE_BAND | OTF_PSD_CORNER_UNDETERMINED |
                      OTF_PSD_MODEL_MISFIT | OTF_PSD_DIFFUSION_IMPLAUSIBLE;
    r.is_calibration = r.converged == 1 && (q & gates) == 0 ? 1 : 0;
}

}  // namespace

otf_psd_options psd_defaults() {
    otf_psd_options o{};
    o.struct_size = sizeof o;
    o.radius_um = 1.75;
    o.temperature_c = 20.0;
    o.bead_density_kg_m3 = 1050.0;
    o.fluid_density_kg_m3 = 998.2;
    return o;
}

const std::array<FieldSpan, 18>& psd_option_fields() {
    static const std::array<FieldSpan, 18> table = {
        OTF_FIELD(otf_psd_options, struct_size),      OTF_FIELD(otf_psd_options, radius_um),
        OTF_FIELD(otf_psd_options, temperature_c),    OTF_FIELD(otf_psd_options, height_um),
        OTF_FIELD(otf_psd_options, camera_exposure_s), OTF_FIELD(otf_psd_options, fit_min_hz),
        OTF_FIELD(otf_psd_options, fit_max_hz),       OTF_FIELD(otf_psd_options, block_length),
        OTF_FIELD(otf_psd_options, hydrodynamic),     OTF_FIELD(otf_psd_options, bead_density_kg_m3),
        OTF_FIELD(otf_psd_options, fluid_density_kg_m3), OTF_FIELD(otf_psd_options, detector),
        OTF_FIELD(otf_psd_options, diode_frequency_hz), OTF_FIELD(otf_psd_options, diode_alpha),
        OTF_FIELD(otf_psd_options, diode_alpha_fixed), OTF_FIELD(otf_psd_options, units),
        OTF_FIELD(otf_psd_options, viscosity_pa_s), OTF_FIELD(otf_psd_options, noise_floor)};
    return table;
}

const std::array<FieldSpan, 41>& psd_result_fields() {
    static const std::array<FieldSpan, 41> table = {
        OTF_FIELD(otf_psd_result, struct_size),
        OTF_FIELD(otf_psd_result, converged),
        OTF_FIELD(otf_psd_result, block_count),
        OTF_FIELD(otf_psd_result, fit_point_count),
        OTF_FIELD(otf_psd_result, block_length),
        OTF_FIELD(otf_psd_result, corner_frequency_hz),
        OTF_FIELD(otf_psd_result, corner_frequency_err_hz),
        OTF_FIELD(otf_psd_result, diffusion_um2_per_s),
        OTF_FIELD(otf_psd_result, diffusion_err_um2_per_s),
        OTF_FIELD(otf_psd_result, diffusion_expected_um2_per_s),
        OTF_FIELD(otf_psd_result, drag_pN_s_per_um),
        OTF_FIELD(otf_psd_result, stiffness_pN_per_um),
        OTF_FIELD(otf_psd_result, stiffness_err_pN_per_um),
        OTF_FIELD(otf_psd_result, equipartition_stiffness_pN_per_um),
        OTF_FIELD(otf_psd_result, equipartition_stiffness_err_pN_per_um),
        OTF_FIELD(otf_psd_result, is_calibration),
        OTF_FIELD(otf_psd_result, quality),
        OTF_FIELD(otf_psd_result, detector),
        OTF_FIELD(otf_psd_result, units),
        OTF_FIELD(otf_psd_result, chi2_per_dof),
        OTF_FIELD(otf_psd_result, backing_percent),
        OTF_FIELD(otf_psd_result, fit_min_hz),
        OTF_FIELD(otf_psd_result, fit_max_hz),
        OTF_FIELD(otf_psd_result, diode_frequency_hz),
        OTF_FIELD(otf_psd_result, diode_frequency_err_hz),
        OTF_FIELD(otf_psd_result, diode_alpha),
        OTF_FIELD(otf_psd_result, diode_alpha_err),
        OTF_FIELD(otf_psd_result, viscosity_pa_s),
        OTF_FIELD(otf_psd_result, diffusion_V2_per_s),
        OTF_FIELD(otf_psd_result, diffusion_err_V2_per_s),
        OTF_FIELD(otf_psd_result, displacement_sensitivity_um_per_V),
        OTF_FIELD(otf_psd_result, displacement_sensitivity_err_um_per_V),
        OTF_FIELD(otf_psd_result, force_sensitivity_pN_per_V),
        OTF_FIELD(otf_psd_result, force_sensitivity_err_pN_per_V),
        OTF_FIELD(otf_psd_result, active),
        OTF_FIELD(otf_psd_result, drive_frequency_hz),
        OTF_FIELD(otf_psd_result, drive_amplitude_um),
        OTF_FIELD(otf_psd_result, drive_power),
        OTF_FIELD(otf_psd_result, drive_power_expected_um2),
        OTF_FIELD(otf_psd_result, noise_floor_per_hz),
        OTF_FIELD(otf_psd_result, noise_floor_err_per_hz)};
    return table;
}

otf_psd_drive drive_defaults() {
    otf_psd_drive d{};
    d.struct_size = sizeof d;
    return d;
}

const std::array<FieldSpan, 3>& drive_fields() {
    static const std::array<FieldSpan, 3> table = {OTF_FIELD(otf_psd_drive, struct_size),
                                                   OTF_FIELD(otf_psd_drive, frequency_hz),
                                                   OTF_FIELD(otf_psd_drive, amplitude_um)};
    return table;
}

namespace {

// The averaged spectrum of a checked trace and, in the same pass, its sums.
Spectrum spectrum_with_sums(const otf_psd_options& o, const double* x, std::size_t count,
                            double sample_rate_hz, TraceSums* sums) {
    validate(o, sample_rate_hz);
    std::size_t length = o.block_length;
    if (length == 0) length = auto_block_length(count);
    else check_block_length(length, count);
    const double scale = unit_scale(o);
    return periodogram(x, count, length, sample_rate_hz, scale * scale, sums);
}

}  // namespace

Spectrum averaged_spectrum(const otf_psd_options& o, const double* x, std::size_t count,
                           double sample_rate_hz) {
    TraceSums sums("x_um", x, count);
    return spectrum_with_sums(o, x, count, sample_rate_hz, &sums);
}

otf_psd_result calibrate_psd(const otf_psd_options& o, const double* x, std::size_t count,
                             double sample_rate_hz, Spectrum* spectrum_out,
                             PsdParameters* parameters_out) {
    TraceSums sums("x_um", x, count);
    Spectrum s = spectrum_with_sums(o, x, count, sample_rate_hz, &sums);
    const Band band = select_band(s, o, sample_rate_hz, {});
    const TraceMoments m = sums.moments(unit_scale(o));
    const double df = sample_rate_hz / static_cast<double>(s.block_length);
    const BandFit fit = fit_thermal(o, band, static_cast<double>(s.block_count), m, sample_rate_hz, df);
    otf_psd_result r = describe(o, fit, band, s, sample_rate_hz, m, count);
    judge(r, o.units != OTF_PSD_UNITS_VOLTS);
    if (parameters_out != nullptr) *parameters_out = fit.p;
    if (spectrum_out != nullptr) *spectrum_out = std::move(s);
    return r;
}

namespace {

// sum_n (x_n - mean) e^{-i 2 pi f n / fs}, by a rotating phasor (renormalised every 1024
// steps so its magnitude stays 1 over millions of samples).
std::complex<double> single_bin(const double* x, std::size_t count, double mean, double f,
                                double sample_rate_hz) {
    const std::complex<double> step = std::polar(1.0, -2 * pi * f / sample_rate_hz);
    std::complex<double> phasor = 1.0, sum = 0.0;
    for (std::size_t i = 0; i < count; ++i) {
        sum += (x[i] - mean) * phasor;
        phasor *= step;
        if ((i & 1023) == 1023) phasor /= std::abs(phasor);
    }
    return sum;
}

// The drive's frequency and amplitude from the stage trace: the strongest line of the
// whole trace's spectrum (one FFT, resolution fs / count), refined to the maximum of its
// Fourier amplitude by golden section inside that line's main lobe (within one bin, where
// it has one maximum), and the amplitude of that sinusoid, 2 |X(f)| / N.
void drive_from_stage(const double* stage_um, std::size_t count, double sample_rate_hz,
                      double* frequency_hz, double* amplitude_um) {
    require_finite_trace("stage_um", stage_um, count);
    double mean = 0;
    for (std::size_t i = 0; i < count; ++i) mean += stage_um[i] / static_cast<double>(count);
    if (*frequency_hz <= 0.0) {
        std::vector<double> centred(stage_um, stage_um + count);
        for (double& v : centred) v -= mean;
        RealTransform fft(count);
        const fftw_complex* transform = fft.run(centred.data());
        std::size_t peak = 1;
        double best = -1;
        for (std::size_t k = 1; k < (count + 1) / 2; ++k) {
            const double p = transform[k][0] * transform[k][0] + transform[k][1] * transform[k][1];
            if (p > best) best = p, peak = k;
        }
        const double bin = sample_rate_hz / static_cast<double>(count);
        const double f = static_cast<double>(peak) * bin;
        double lo = f - bin, hi = f + bin;
        const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
        auto magnitude = [&](double g) { return std::abs(single_bin(stage_um, count, mean, g, sample_rate_hz)); };
        double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
        double fa = magnitude(a), fb = magnitude(b);
        for (int i = 0; i < 40 && hi - lo > 1e-9 * f; ++i) {
            if (fa > fb) {
                hi = b, b = a, fb = fa;
                a = hi - golden * (hi - lo), fa = magnitude(a);
            } else {
                lo = a, a = b, fa = fb;
                b = lo + golden * (hi - lo), fb = magnitude(b);
            }
        }
        *frequency_hz = 0.5 * (lo + hi);
    }
    if (*amplitude_um <= 0.0)
        *amplitude_um = 2.0 * std::abs(single_bin(stage_um, count, mean, *frequency_hz, sample_rate_hz)) /
                        static_cast<double>(count);
}

// A block length near `preferred` on whose frequency grid f_d falls (to within 1 % of a
// bin), so the spike does not leak into its neighbours.
std::size_t drive_block_length(double drive_hz, double sample_rate_hz, std::size_t preferred,
                               std::size_t count, bool fixed) {
    auto offset = [&](std::size_t n) {
        const double bins = static_cast<double>(n) * drive_hz / sample_rate_hz;
        return std::fabs(bins - std::round(bins));
    };
    if (fixed) {
        if (offset(preferred) > 0.01)
            throw Error(OTF_E_DOMAIN, "block_length " + std::to_string(preferred) +
                                          " puts the drive frequency between two bins: use a "
                                          "multiple of sample_rate_hz / drive frequency = " +
                                          number(sample_rate_hz / drive_hz) + ", or 0 (automatic)");
        return preferred;
    }
    std::size_t best = 0;
    double best_offset = 1.0;
    const std::size_t longest = std::min(2 * preferred, count / min_blocks);
    for (std::size_t n = std::max<std::size_t>(preferred / 2, min_block_length); n <= longest; ++n) {
        const double d = offset(n);
        const bool closer = best == 0 || (d < best_offset - 1e-12) ||
                            (d <= best_offset + 1e-12 &&
                             std::llabs(static_cast<long long>(n) - static_cast<long long>(preferred)) <
                                 std::llabs(static_cast<long long>(best) - static_cast<long long>(preferred)));
        if (std::round(static_cast<double>(n) * drive_hz / sample_rate_hz) >= 1 && closer)
            best = n, best_offset = d;
    }
    if (best == 0 || best_offset > 0.01)
        throw Error(OTF_E_DOMAIN, "no block length between " + std::to_string(preferred / 2) +
                                      " and " + std::to_string(longest) +
                                      " samples puts the drive frequency " + number(drive_hz) +
                                      " Hz on a frequency bin; give block_length as a multiple "
                                      "of sample_rate_hz / drive frequency");
    return best;
}

}  // namespace

otf_psd_result calibrate_psd_active(const otf_psd_options& o, const otf_psd_drive& drive,
                                    const double* signal, const double* stage_um,
                                    std::size_t count, double sample_rate_hz) {
    validate(o, sample_rate_hz);
    require_finite_trace("signal", signal, count);
    require_non_negative("drive.frequency_hz", drive.frequency_hz);
    require_non_negative("drive.amplitude_um", drive.amplitude_um);
    double drive_hz = drive.frequency_hz, amplitude_um = drive.amplitude_um;
    const std::size_t preferred = o.block_length != 0 ? o.block_length : auto_block_length(count);
    if (drive_hz == 0.0 || amplitude_um == 0.0) {
        if (stage_um == nullptr)
            throw Error(OTF_E_NULL, "stage_um is NULL: without a stage trace the drive needs both "
                                    "frequency_hz and amplitude_um");
        drive_from_stage(stage_um, count, sample_rate_hz, &drive_hz, &amplitude_um);
    }
    if (!(drive_hz < 0.5 * sample_rate_hz))
        throw Error(OTF_E_DOMAIN, "the drive frequency " + number(drive_hz) +
                                      " Hz is not below the Nyquist frequency");
    const std::size_t length = drive_block_length(drive_hz, sample_rate_hz, preferred, count, o.block_length != 0);
    check_block_length(length, count);
    const double scale = unit_scale(o);
    TraceSums sums("signal", signal, count);
    const Spectrum s = periodogram(signal, count, length, sample_rate_hz, scale * scale, &sums);
    const double df = sample_rate_hz / static_cast<double>(length);
    const std::size_t drive_bin = static_cast<std::size_t>(std::llround(drive_hz / df)) - 1;
    if (drive_bin >= s.power.size())
        throw Error(OTF_E_DOMAIN, "the drive frequency " + number(drive_hz) + " Hz is outside the spectrum");
    // The spike's bin and its neighbours stay out of the thermal fit.
    std::vector<std::size_t> excluded = {drive_bin, drive_bin + 1};
    if (drive_bin > 0) excluded.push_back(drive_bin - 1);
    const Band band = select_band(s, o, sample_rate_hz, excluded);
    const TraceMoments m = sums.moments(scale);
    const BandFit fit = fit_thermal(o, band, static_cast<double>(s.block_count), m, sample_rate_hz, df);
    otf_psd_result r = describe(o, fit, band, s, sample_rate_hz, m, count);

    // The spike above the thermal spectrum: the drive's power at +f_d is W_ex / 2 of the
    // two-sided density times the bin width; its expected value is the bead's response to
    // the moving fluid, x = A f_d / sqrt(f_c^2 + f_d^2) (Tolic-Norrelykke et al. 2006).
    const double f_bin = s.frequency_hz[drive_bin];
    const SpectrumModel at_drive(o, sample_rate_hz, {f_bin});
    std::vector<double> thermal;
    at_drive.evaluate(fit.p, thermal);
    const double spike = (s.power[drive_bin] - thermal[0]) * df;
    const double blocks = static_cast<double>(s.block_count);
    // A deterministic line in Gaussian noise of power P: var(P_obs) = (2 S P + P^2) / M.
    const double spike_err =
        std::sqrt((2.0 * std::max(spike, 0.0) * thermal[0] * df + thermal[0] * df * thermal[0] * df) / blocks);
    if (!(spike > 5.0 * spike_err))
        throw Error(OTF_E_DOMAIN, "the drive at " + number(drive_hz) + " Hz does not stand out of the "
                                  "thermal spectrum (its excess is " + number(spike / (thermal[0] * df)) +
                                  " x the thermal power in its bin): a larger amplitude or a longer trace is needed");
    const double fc = fit.p.corner_hz;
    const double response = 1.0 + fc * fc / (drive_hz * drive_hz);
    const double expected_um2 = amplitude_um * amplitude_um / (2.0 * response);
    const double measured = 2.0 * spike / at_drive.detector_gain(fit.p, f_bin);
    const double rd = std::sqrt(expected_um2 / measured);
    // ln W_th depends on f_c through the response: d ln W_th / d ln f_c = -2 (f_c/f_d)^2 / response.
    const double dln_expected = -2.0 * (fc * fc / (drive_hz * drive_hz)) / response;
    const double var_ln_rd =
        0.25 * (spike_err * spike_err / (spike * spike) + dln_expected * dln_expected * fit.covariance(0, 0));
    const double kT = trap::thermal_energy_pN_um(o.temperature_c);
    const double diffusion_um2 = rd * rd * fit.p.diffusion;
    const double gamma = kT / diffusion_um2;

    r.active = 1;
    r.drive_frequency_hz = drive_hz;
    r.drive_amplitude_um = amplitude_um;
    r.drive_power = 2.0 * spike;
    r.drive_power_expected_um2 = expected_um2;
    r.displacement_sensitivity_um_per_V = rd;
    r.displacement_sensitivity_err_um_per_V = rd * std::sqrt(var_ln_rd);
    r.diffusion_um2_per_s = diffusion_um2;
    r.diffusion_err_um2_per_s = diffusion_um2 * std::sqrt(4 * var_ln_rd + fit.covariance(1, 1));
    r.drag_pN_s_per_um = gamma;
    r.stiffness_pN_per_um = 2 * pi * gamma * fc;
    // ln kappa = ln kT - 2 ln Rd - ln D_V + ln f_c (the Rd and D_V errors taken as independent).
    const double var_ln_kappa = 4 * var_ln_rd + fit.covariance(1, 1) + fit.covariance(0, 0) -
                                2 * fit.covariance(0, 1);
    r.stiffness_err_pN_per_um = r.stiffness_pN_per_um * std::sqrt(std::max(var_ln_kappa, 0.0));
    r.force_sensitivity_pN_per_V = rd * r.stiffness_pN_per_um;
    r.force_sensitivity_err_pN_per_V =
        r.force_sensitivity_pN_per_V * std::sqrt(std::max(var_ln_kappa + var_ln_rd, 0.0));
    // Equipartition on the thermal part of the variance: the drive's W_ex is taken out.
    const double relative_err = r.equipartition_stiffness_err_pN_per_um / r.equipartition_stiffness_pN_per_um;
    const double thermal_variance = restored_variance(o, fit, s, sample_rate_hz, m, r.drive_power);
    r.equipartition_stiffness_pN_per_um =
        thermal_variance > 0.0 ? kT / (rd * rd * thermal_variance) : 0.0;
    r.equipartition_stiffness_err_pN_per_um = relative_err * r.equipartition_stiffness_pN_per_um;
    if (o.units != OTF_PSD_UNITS_VOLTS) {
        r.diffusion_V2_per_s = 0.0;
        r.diffusion_err_V2_per_s = 0.0;
    }
    judge(r, false);
    return r;
}

}  // namespace otf::calibration
