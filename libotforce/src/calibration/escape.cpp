#include "calibration/escape.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include <Eigen/Dense>

#include "calibration/distributions.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"
#include "fit/minimize.hpp"
#include "physics/hydrodynamics.hpp"

namespace otf::calibration {

namespace {

using constants::pi;

// One ramp's escape: the speed lies in (low, high]; `censored` ramps held up to `low`.
struct RampEscape {
    double low = 0, high = 0;
    bool censored = false;
    std::size_t escape_index = 0;  // first escaped sample (or the sample count)
    std::vector<std::size_t> order;  // sample indices in time order
};

// The escape-speed distribution in standard form: location mu, scale (sigma or s).
struct Distribution {
    int kind;
    double cdf(double z) const {
        return kind == OTF_ESCAPE_NORMAL ? 0.5 * std::erfc(-z / std::sqrt(2.0))
                                         : 1.0 / (1.0 + std::exp(-z));
    }
    double survival(double z) const { return cdf(-z); }  // both are symmetric
    double log_pdf(double z) const {
        if (kind == OTF_ESCAPE_NORMAL) return -0.5 * z * z - 0.5 * std::log(2.0 * pi);
        const double a = std::fabs(z);  // log(e^-a / (1 + e^-a)^2), stable in both tails
        return -a - 2.0 * std::log1p(std::exp(-a));
    }
    // Standard deviation per unit scale.
    double sd_per_scale() const { return kind == OTF_ESCAPE_NORMAL ? 1.0 : pi / std::sqrt(3.0); }
    double quantile(double p) const {
        return kind == OTF_ESCAPE_NORMAL ? normal_quantile(p) : std::log(p / (1.0 - p));
    }
};

// log P(low < v <= high) in the standard variable; from the tail nearer the interval so a
// tail probability does not cancel to zero.
double log_interval(const Distribution& d, double z_low, double z_high) {
    const double p = z_low > 0 ? d.survival(z_low) - d.survival(z_high)
                               : d.cdf(z_high) - d.cdf(z_low);
    if (p > 1e-300) return std::log(p);
    return d.log_pdf(0.5 * (z_low + z_high)) + std::log(z_high - z_low);
}

double wall_or_bulk(double radius_um, double height_um) {
    return height_um == 0.0 ? 1.0 : physics::faxen_parallel(radius_um, height_um);
}

void require_fraction(const char* name, double value, bool zero_ok) {
    require_finite(name, value);
    if (!((zero_ok ? value >= 0.0 : value > 0.0) && value < 1.0))
        throw Error(OTF_E_DOMAIN, std::string(name) + " is " + std::to_string(value) +
                                      (zero_ok ? "; it must be in [0, 1)" : "; it must be in (0, 1)"));
}

}  // namespace

otf_escape_options escape_defaults() {
    otf_escape_options o{};
    o.struct_size = sizeof o;
    o.radius_um = 1.75;
    o.temperature_c = 20.0;
    o.working_height_um = 1.925;
    o.ramp_height_um = 0.0;
    o.threshold_um = 0.0;
    o.linear_fraction = 0.2;
    o.distribution = OTF_ESCAPE_NORMAL;
    o.confidence = 0.95;
    o.safety_margin = 0.0;
    o.governor_escape_probability = 0.01;
    o.display_force_cap_N = constants::force_max_N;
    o.stylus_mm_per_sample_um = 1.0 / constants::sample_um_per_haptic_mm;
    o.max_stable_damping_Ns_per_mm = constants::omni_max_damping_N_s_per_mm;
    return o;
}

const std::array<FieldSpan, 14>& escape_option_fields() {
    static const std::array<FieldSpan, 14> table = {
        OTF_FIELD(otf_escape_options, struct_size),
        OTF_FIELD(otf_escape_options, radius_um),
        OTF_FIELD(otf_escape_options, temperature_c),
        OTF_FIELD(otf_escape_options, working_height_um),
        OTF_FIELD(otf_escape_options, ramp_height_um),
        OTF_FIELD(otf_escape_options, threshold_um),
        OTF_FIELD(otf_escape_options, linear_fraction),
        OTF_FIELD(otf_escape_options, distribution),
        OTF_FIELD(otf_escape_options, confidence),
        OTF_FIELD(otf_escape_options, safety_margin),
        OTF_FIELD(otf_escape_options, governor_escape_probability),
        OTF_FIELD(otf_escape_options, display_force_cap_N),
        OTF_FIELD(otf_escape_options, stylus_mm_per_sample_um),
        OTF_FIELD(otf_escape_options, max_stable_damping_Ns_per_mm)};
    return table;
}

const std::array<FieldSpan, 23>& escape_result_fields() {
    static const std::array<FieldSpan, 23> table = {
        OTF_FIELD(otf_escape_result, struct_size),
        OTF_FIELD(otf_escape_result, converged),
        OTF_FIELD(otf_escape_result, ramp_count),
        OTF_FIELD(otf_escape_result, escaped_count),
        OTF_FIELD(otf_escape_result, drag_point_count),
        OTF_FIELD(otf_escape_result, escape_velocity_um_s),
        OTF_FIELD(otf_escape_result, escape_velocity_err_um_s),
        OTF_FIELD(otf_escape_result, escape_velocity_low_um_s),
        OTF_FIELD(otf_escape_result, escape_velocity_high_um_s),
        OTF_FIELD(otf_escape_result, escape_velocity_spread_um_s),
        OTF_FIELD(otf_escape_result, escape_velocity_spread_err_um_s),
        OTF_FIELD(otf_escape_result, escape_velocity_spread_low_um_s),
        OTF_FIELD(otf_escape_result, escape_velocity_spread_high_um_s),
        OTF_FIELD(otf_escape_result, drag_pN_s_per_um),
        OTF_FIELD(otf_escape_result, escape_force_pN),
        OTF_FIELD(otf_escape_result, escape_force_err_pN),
        OTF_FIELD(otf_escape_result, stiffness_pN_per_um),
        OTF_FIELD(otf_escape_result, stiffness_err_pN_per_um),
        OTF_FIELD(otf_escape_result, bulk_escape_velocity_um_s),
        OTF_FIELD(otf_escape_result, faxen_factor),
        OTF_FIELD(otf_escape_result, max_velocity_um_s),
        OTF_FIELD(otf_escape_result, governor_velocity_um_s),
        OTF_FIELD(otf_escape_result, haptic_damping_Ns_per_mm)};
    return table;
}

otf_escape_result calibrate_escape(const otf_escape_options& o, const EscapeSamples& s,
                                   std::vector<double>& ramp_escapes) {
    // --- options -------------------------------------------------------------------------
    const double radius_um = require_positive("radius_um", o.radius_um);
    const double viscosity = physics::water_viscosity_pa_s(o.temperature_c);
    const double working_factor = physics::faxen_parallel(radius_um, o.working_height_um);
    const double ramp_factor =
        wall_or_bulk(radius_um, require_non_negative("ramp_height_um", o.ramp_height_um));
    const double threshold_um =
        require_non_negative("threshold_um", o.threshold_um) == 0.0 ? radius_um : o.threshold_um;
    require_positive("linear_fraction", o.linear_fraction);
    if (o.linear_fraction > 1.0)
        throw Error(OTF_E_DOMAIN, "linear_fraction is " + std::to_string(o.linear_fraction) +
                                      "; it must be in (0, 1]");
    if (o.distribution != OTF_ESCAPE_NORMAL && o.distribution != OTF_ESCAPE_LOGISTIC)
        throw Error(OTF_E_INVALID_ARG, "distribution is " + std::to_string(o.distribution) +
                                           "; it must be OTF_ESCAPE_NORMAL or OTF_ESCAPE_LOGISTIC");
    require_fraction("confidence", o.confidence, false);
    require_fraction("safety_margin", o.safety_margin, true);
    require_fraction("governor_escape_probability", o.governor_escape_probability, false);
    require_positive("display_force_cap_N", o.display_force_cap_N);
    require_positive("stylus_mm_per_sample_um", o.stylus_mm_per_sample_um);
    require_positive("max_stable_damping_Ns_per_mm", o.max_stable_damping_Ns_per_mm);
    const Distribution dist{o.distribution};

    // --- samples, grouped by ramp and ordered in time ----------------------------------
    std::map<std::int32_t, RampEscape> ramps;
    for (std::size_t i = 0; i < s.count; ++i) {
        const std::string where = "sample " + std::to_string(i);
        if (!std::isfinite(s.t_s[i]) || !std::isfinite(s.stage_velocity_um_s[i]))
            throw Error(OTF_E_INVALID_ARG, where + ": t_s and stage_velocity_um_s must be finite");
        if (std::isinf(s.offset_x_um[i]) || std::isinf(s.offset_y_um[i]))
            throw Error(OTF_E_INVALID_ARG, where + ": an offset is infinite (NaN marks a lost bead)");
        ramps[s.ramp[i]].order.push_back(i);
    }
    for (auto& entry : ramps) {
        // A named reference, not a structured binding: lambdas below capture it (C++17).
        const auto id = entry.first;
        auto& r = entry.second;
        if (r.order.size() < 2)
            throw Error(OTF_E_DOMAIN, "ramp " + std::to_string(id) + " has " +
                                          std::to_string(r.order.size()) +
                                          " sample; a ramp needs at least 2");
        std::stable_sort(r.order.begin(), r.order.end(),
                         [&](std::size_t a, std::size_t b) { return s.t_s[a] < s.t_s[b]; });
        // The escape: the first sample past the threshold or lost.
        r.escape_index = r.order.size();
        for (std::size_t k = 0; k < r.order.size(); ++k) {
            const std::size_t i = r.order[k];
            const double x = s.offset_x_um[i], y = s.offset_y_um[i];
            if (std::isnan(x) || std::isnan(y) || std::hypot(x, y) > threshold_um) {
                r.escape_index = k;
                break;
            }
        }
        auto speed = [&](std::size_t k) { return std::fabs(s.stage_velocity_um_s[r.order[k]]); };
        if (r.escape_index == r.order.size()) {
            r.censored = true;
            for (std::size_t k = 0; k < r.order.size(); ++k) r.low = std::max(r.low, speed(k));
        } else {
            const double before = r.escape_index > 0 ? speed(r.escape_index - 1) : 0.0;
            r.low = std::min(before, speed(r.escape_index));
            r.high = std::max(before, speed(r.escape_index));
        }
    }
    std::size_t escaped = 0;
    double top_speed = 0, mean = 0, mean_sq = 0;
    for (const auto& [id, r] : ramps) {
        top_speed = std::max(top_speed, r.censored ? r.low : r.high);
        if (r.censored) continue;
        const double mid = 0.5 * (r.low + r.high);
        ++escaped;
        mean += mid;
        mean_sq += mid * mid;
    }
    if (escaped < 3)
        throw Error(OTF_E_DOMAIN, std::to_string(escaped) + " of " + std::to_string(ramps.size()) +
                                      " ramps escaped; fitting the escape distribution needs "
                                      "at least 3 escapes");
    mean /= static_cast<double>(escaped);
    const double sd0 = std::sqrt(std::max(mean_sq / escaped - mean * mean, 0.0));

    // --- maximum likelihood over (mu, ln scale), with censoring -------------------------
    auto negative_log_likelihood = [&](const std::vector<double>& p) {
        const double mu = p[0], scale = std::exp(p[1]);
        double nll = 0.0;
        for (const auto& [id, r] : ramps) {
            const double zl = (r.low - mu) / scale;
            if (r.censored) {
                nll -= std::log(std::max(dist.survival(zl), 1e-300));
            } else if (r.high - r.low <= 1e-12 * top_speed) {
                nll -= dist.log_pdf(zl) - std::log(scale);  // an exact observation
            } else {
                nll -= log_interval(dist, zl, (r.high - mu) / scale);
            }
        }
        return nll;
    };
    const double scale0 = std::max(sd0, 0.02 * mean) / dist.sd_per_scale();
    const fit::Minimum m = fit::minimize(
        negative_log_likelihood, {mean, std::log(scale0)},
        {{0.0, std::log(1e-6 * top_speed)}, {10.0 * top_speed, std::log(10.0 * top_speed)}},
        1e-10, 5000);
    Eigen::VectorXd se;
    Eigen::MatrixXd cov;
    const bool have_errors = fit::standard_errors(se, cov, fit::hessian(negative_log_likelihood, m.x));
    if (!have_errors) se = Eigen::VectorXd::Constant(2, std::numeric_limits<double>::infinity());

    otf_escape_result r{};
    r.struct_size = sizeof r;
    r.converged = m.converged && have_errors;
    r.ramp_count = static_cast<std::int32_t>(std::min<std::size_t>(ramps.size(), INT32_MAX));
    r.escaped_count = static_cast<std::int32_t>(escaped);
    const double z = two_sided_z(o.confidence);
    const double mu = m.x[0], scale = std::exp(m.x[1]);
    r.escape_velocity_um_s = mu;
    r.escape_velocity_err_um_s = se(0);
    r.escape_velocity_low_um_s = mu - z * se(0);
    r.escape_velocity_high_um_s = mu + z * se(0);
    // The spread's interval is taken on ln(scale), where the likelihood is closer to normal.
    const double sd = scale * dist.sd_per_scale();
    r.escape_velocity_spread_um_s = sd;
    r.escape_velocity_spread_err_um_s = sd * se(1);
    r.escape_velocity_spread_low_um_s = sd * std::exp(-z * se(1));
    r.escape_velocity_spread_high_um_s = sd * std::exp(z * se(1));

    // --- forces and limits (physics.md sections 2, 4, 6) --------------------------------------
    const double gamma0 = physics::stokes_drag_pN_s_per_um(radius_um, viscosity);
    const double gamma = gamma0 * ramp_factor;
    r.drag_pN_s_per_um = gamma;
    r.escape_force_pN = gamma * mu;  // F_esc = gamma v_esc
    r.escape_force_err_pN = gamma * se(0);
    r.bulk_escape_velocity_um_s = mu * ramp_factor;
    r.faxen_factor = working_factor;
    const double keep = 1.0 - o.safety_margin;
    r.max_velocity_um_s = r.bulk_escape_velocity_um_s / working_factor * keep;
    const double governor_at_ramp = mu + scale * dist.quantile(o.governor_escape_probability);
    r.governor_velocity_um_s = std::clamp(governor_at_ramp * ramp_factor / working_factor * keep,
                                          0.0, r.max_velocity_um_s);
    // physics.md section 4: the damping that caps stylus speed at the force cap, clamped to what
    // the device renders stably; the governor, not the damping, enforces the speed limit.
    const double stylus_limit_mm_s = r.max_velocity_um_s * o.stylus_mm_per_sample_um;
    r.haptic_damping_Ns_per_mm =
        stylus_limit_mm_s > 0.0
            ? std::min(o.display_force_cap_N / stylus_limit_mm_s, o.max_stable_damping_Ns_per_mm)
            : o.max_stable_damping_Ns_per_mm;

    // --- drag method: offset = (gamma / kappa) v below escape (physics.md section 6) ---------
    std::vector<double> v, ox, oy;
    for (const auto& [id, ramp] : ramps) {
        const double limit =
            o.linear_fraction * (ramp.censored ? std::min(ramp.low, mu) : 0.5 * (ramp.low + ramp.high));
        for (std::size_t k = 0; k < ramp.escape_index; ++k) {
            const std::size_t i = ramp.order[k];
            if (std::fabs(s.stage_velocity_um_s[i]) > limit) continue;
            // Signed: the offset follows the velocity's sign, so ramps that move the stage
            // back and forth (piezo travel is short) regress on one line.
            v.push_back(s.stage_velocity_um_s[i]);
            ox.push_back(s.offset_x_um[i]);
            oy.push_back(s.offset_y_um[i]);
        }
    }
    const std::size_t n = v.size();
    r.drag_point_count = static_cast<std::int32_t>(std::min<std::size_t>(n, INT32_MAX));
    if (n < 3)
        throw Error(OTF_E_DOMAIN, std::to_string(n) + " samples lie below linear_fraction of the "
                                                      "escape speed; the drag method needs at least 3");
    double v_mean = 0;
    for (double value : v) v_mean += value / static_cast<double>(n);
    double svv = 0;
    for (double value : v) svv += (value - v_mean) * (value - v_mean);
    if (!(svv > 1e-12 * v_mean * v_mean * static_cast<double>(n) + 1e-300))
        throw Error(OTF_E_DOMAIN, "every drag-method sample has the same speed; the slope of offset "
                                  "against speed is undefined");
    // Ordinary least squares with an intercept (the trap centre may be off by a little), one
    // axis at a time: slope and its standard error.
    auto slope = [&](const std::vector<double>& y, double& slope_err) {
        double y_mean = 0;
        for (double value : y) y_mean += value / static_cast<double>(n);
        double svy = 0;
        for (std::size_t i = 0; i < n; ++i) svy += (v[i] - v_mean) * (y[i] - y_mean);
        const double b = svy / svv;
        double ssr = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const double res = y[i] - y_mean - b * (v[i] - v_mean);
            ssr += res * res;
        }
        slope_err = std::sqrt(ssr / static_cast<double>(n - 2) / svv);
        return b;
    };
    double ex = 0, ey = 0;
    const double sx = slope(ox, ex), sy = slope(oy, ey);
    const double along = std::hypot(sx, sy);  // um of offset per um/s, along the ramp
    const double along_err = along > 0 ? std::hypot(sx * ex, sy * ey) / along : 0.0;
    if (!(along > 3.0 * along_err) || !(along > 0.0))
        throw Error(OTF_E_DOMAIN, "the bead offset does not grow measurably with stage speed "
                                  "below escape; the drag method cannot give a stiffness");
    r.stiffness_pN_per_um = gamma / along;
    r.stiffness_err_pN_per_um = r.stiffness_pN_per_um * along_err / along;

    ramp_escapes.clear();
    for (const auto& [id, ramp] : ramps)
        ramp_escapes.push_back(ramp.censored ? 0.0 : 0.5 * (ramp.low + ramp.high));
    return r;
}

otf_trap_options trap_options_from_escape(const otf_trap_options& base,
                                          const otf_escape_result& result,
                                          const otf_escape_options& options) {
    otf_trap_options t = base;
    t.radius_um = options.radius_um;
    t.temperature_c = options.temperature_c;
    t.height_um = options.working_height_um;
    t.stiffness_x_pN_per_um = result.stiffness_pN_per_um;
    t.stiffness_y_pN_per_um = result.stiffness_pN_per_um;
    t.escape_force_pN = result.escape_force_pN;
    return t;
}

}  // namespace otf::calibration
