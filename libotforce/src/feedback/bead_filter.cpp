#include "feedback/bead_filter.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "core/error.hpp"

namespace otf::feedback {

namespace {

// The contact detector (physics.md section 11): the innovations of a well-modelled filter
// are white with unit variance once normalised; their average over ~1.5 ms stays below
// this many of its own standard deviations but for a force the model did not expect.
constexpr double alarm_window_s = 0.001;
constexpr double alarm_sigmas = 3.5;

}  // namespace

BeadFilter::BeadFilter(const BeadFilterModel& m)
    : measurement_var_um2_(std::pow(require_positive("detector_noise_um", m.detector_noise_um), 2)) {
    require_positive("force_drift_pN_per_sqrt_s", m.force_drift_pN_per_sqrt_s);
    require_positive("thermal_energy_pN_um", m.thermal_energy_pN_um);
    for (int i = 0; i < 3; ++i) {
        const double kappa = require_positive("stiffness_pN_per_um", m.stiffness_pN_per_um[i]);
        const double gamma = require_positive("drag_pN_s_per_um", m.drag_pN_s_per_um[i]);
        Axis& a = axes_[static_cast<std::size_t>(i)];
        a.stiffness_pN_per_um = kappa;
        a.relax_per_s = kappa / gamma;
        a.thermal_var_um2 = m.thermal_energy_pN_um / kappa;  // equipartition, physics.md 6
        a.drift_um2_per_s = std::pow(m.force_drift_pN_per_sqrt_s / kappa, 2);
        a.x.setZero();
        a.p.setZero();
        a.alarm = 0;
    }
}

// physics.md section 11: the excursion b is an Ornstein-Uhlenbeck process, exactly
// b(t + dt) = c b(t) + w with c = exp(-dt kappa / gamma) and var w = (k_B T / kappa)(1 - c^2);
// the mean m is a random walk of variance drift dt.
void BeadFilter::predict(Axis& a, double dt_s) {
    const double c = std::exp(-a.relax_per_s * dt_s);
    a.x[1] *= c;
    Eigen::Matrix2d f = Eigen::Matrix2d::Identity();
    f(1, 1) = c;
    Eigen::Matrix2d q = Eigen::Matrix2d::Zero();
    q(0, 0) = a.drift_um2_per_s * dt_s;
    q(1, 1) = a.thermal_var_um2 * (1 - c * c);
    a.p = f * a.p * f.transpose() + q;
}

// The detector sees z = m + b + noise.
void BeadFilter::correct(Axis& a, double z_um) const {
    const Eigen::RowVector2d h(1.0, 1.0);
    const double s = (h * a.p * h.transpose())(0, 0) + measurement_var_um2_;
    const Eigen::Vector2d k = a.p * h.transpose() / s;
    const double innovation = z_um - a.x.sum();
    a.x += k * innovation;
    // Joseph form: stays symmetric positive definite in floating point.
    const Eigen::Matrix2d i_kh = Eigen::Matrix2d::Identity() - k * h;
    a.p = i_kh * a.p * i_kh.transpose() + k * measurement_var_um2_ * k.transpose();
}

bool BeadFilter::update(double time_s, const Eigen::Vector3d& offset_um) {
    if (!std::isfinite(time_s) || !offset_um.allFinite()) return false;
    if (!started_) {
        // The first offset: the mean is there, within the thermal spread of the bead.
        for (int i = 0; i < 3; ++i) {
            Axis& a = axes_[static_cast<std::size_t>(i)];
            a.x << offset_um[i], 0.0;
            a.p << a.thermal_var_um2, 0.0, 0.0, a.thermal_var_um2;
            a.alarm = 0;
        }
        started_ = true;
        time_s_ = time_s;
        return true;
    }
    if (time_s < time_s_) return false;
    const double dt_s = time_s - time_s_;
    // The alarm's average over alarm_window_s whatever the sample rate; its sd under the
    // model is sqrt(w / (2 - w)) for the weight w.
    const double w = 1.0 - std::exp(-std::max(dt_s, 1e-6) / alarm_window_s);
    const double alarm_sd = std::sqrt(w / (2.0 - w));
    for (int i = 0; i < 3; ++i) {
        Axis& a = axes_[static_cast<std::size_t>(i)];
        predict(a, dt_s);
        const Eigen::RowVector2d h(1.0, 1.0);
        const double innovation = offset_um[i] - a.x.sum();
        const double s = (h * a.p * h.transpose())(0, 0) + measurement_var_um2_;
        a.alarm += (innovation / std::sqrt(s) - a.alarm) * w;
        // A force the model did not expect (a contact): the mean takes up the unexplained
        // offset, and what the filter had put down to thermal motion, at once instead of
        // over the filter's delay (a covariance reset for a manoeuvre: Bar-Shalom, Li and
        // Kirubarajan, Estimation with Applications to Tracking and Navigation, Wiley
        // 2001, section 11.2).
        if (std::abs(a.alarm) > alarm_sigmas * alarm_sd) {
            a.p(0, 0) += std::pow(std::abs(innovation) + std::abs(a.x[1]), 2);
            a.alarm = 0;
        }
        correct(a, offset_um[i]);
    }
    time_s_ = time_s;
    return true;
}

Eigen::Vector3d BeadFilter::mean_um() const {
    return {axes_[0].x[0], axes_[1].x[0], axes_[2].x[0]};
}

FilterSteadyState BeadFilter::steady_state(double period_s) const {
    require_positive("period_s", period_s);
    Axis a = axes_[0];
    a.p << a.thermal_var_um2, 0.0, 0.0, a.thermal_var_um2;
    const Eigen::RowVector2d h(1.0, 1.0);
    Eigen::Vector2d k = Eigen::Vector2d::Zero();
    for (int n = 0; n < 100000; ++n) {
        predict(a, period_s);
        const double s = (h * a.p * h.transpose())(0, 0) + measurement_var_um2_;
        const Eigen::Vector2d next = a.p * h.transpose() / s;
        const Eigen::Matrix2d i_kh = Eigen::Matrix2d::Identity() - next * h;
        a.p = i_kh * a.p * i_kh.transpose() + next * measurement_var_um2_ * next.transpose();
        const bool settled = (next - k).norm() <= 1e-13 * next.norm();
        k = next;
        if (settled) break;
    }
    const double c = std::exp(-a.relax_per_s * period_s);
    Eigen::Matrix2d f = Eigen::Matrix2d::Identity();
    f(1, 1) = c;
    // The estimate's recursion x_n = A x_{n-1} + K z_n, A = (I - K H) F; the mean's impulse
    // response h_n = e1 A^n K sums to its DC gain; its first moment over that is the lag.
    const Eigen::Matrix2d big_a = (Eigen::Matrix2d::Identity() - k * h) * f;
    const Eigen::Matrix2d inv = (Eigen::Matrix2d::Identity() - big_a).inverse();
    const double gain = (inv * k)[0];
    const double moment = (big_a * inv * inv * k)[0];
    // The estimate's spread with the mean held still: the state [b, x] driven by the
    // thermal kicks and the detector noise, its stationary covariance by iteration.
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    m(0, 0) = c;
    m.block<2, 1>(1, 0) = k * c;
    m.block<2, 2>(1, 1) = big_a;
    Eigen::Matrix<double, 3, 2> g = Eigen::Matrix<double, 3, 2>::Zero();
    g(0, 0) = 1;
    g.block<2, 1>(1, 0) = k;
    g.block<2, 1>(1, 1) = k;
    const Eigen::Matrix2d noise =
        Eigen::Vector2d(a.thermal_var_um2 * (1 - c * c), measurement_var_um2_).asDiagonal();
    Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
    for (int n = 0; n < 200000; ++n) {
        const Eigen::Matrix3d next = m * sigma * m.transpose() + g * noise * g.transpose();
        const bool settled = (next - sigma).norm() <= 1e-14 * next.norm();
        sigma = next;
        if (settled) break;
    }
    return {moment / gain * period_s, a.stiffness_pN_per_um * std::sqrt(sigma(1, 1))};
}

}  // namespace otf::feedback
