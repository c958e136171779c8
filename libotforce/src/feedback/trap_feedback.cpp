#include "feedback/trap_feedback.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace otf::feedback {

namespace {

Eigen::Vector3d vec(const trap::Vec3& v) { return {v[0], v[1], v[2]}; }

BeadFilterModel filter_model(const trap::TrapModel& trap, const otf_session_options& o) {
    return {vec(trap.stiffness_pN_per_um()), vec(trap.drag_pN_s_per_um()),
            trap.thermal_energy_pN_um(), o.detector_noise_um, o.trap_force_drift_pN_per_sqrt_s};
}

// The force falls short of Hooke's kappa d by the factor exp(-s^2 / (2 s_max^2))
// (physics.md section 6); it is `nonlinearity` short where s / s_max is this.
double onset_of(double nonlinearity) {
    if (!(nonlinearity > 0 && nonlinearity < 1))
        throw Error(OTF_E_DOMAIN, "escape_warning_nonlinearity must lie between 0 and 1");
    return std::sqrt(-2.0 * std::log(1.0 - nonlinearity));
}

EscapeCueOptions cue_options(const otf_session_options& o) {
    require_non_negative("escape_cue_amplitude_N", o.escape_cue_amplitude_N);
    require_positive("escape_cue_frequency_hz", o.escape_cue_frequency_hz);
    require_non_negative("escape_cue_duration_s", o.escape_cue_duration_s);
    if (o.escape_cue_amplitude_N > o.force_max_N)
        throw Error(OTF_E_DOMAIN, "escape_cue_amplitude_N must be at most force_max_N");
    // A sine of amplitude A at f changes by up to 2 pi f A per second: the step limit would
    // flatten a cue that moves faster than max_force_step_N per tick.
    const double per_tick_N = 2 * M_PI * o.escape_cue_frequency_hz * o.escape_cue_amplitude_N * o.period_s;
    if (per_tick_N > o.max_force_step_N)
        throw Error(OTF_E_DOMAIN, "the escape cue changes by " + std::to_string(per_tick_N) +
                                      " N per tick, more than max_force_step_N: lower its "
                                      "amplitude or frequency");
    return {onset_of(o.escape_warning_nonlinearity), o.escape_cue_amplitude_N,
            o.escape_cue_frequency_hz, o.escape_cue_duration_s};
}

}  // namespace

otf_trap_options trap_options_of(const otf_session_options& o) {
    otf_trap_options t = trap::TrapModel::defaults();
    t.radius_um = o.trap_radius_um;
    t.temperature_c = o.trap_temperature_c;
    t.height_um = o.trap_height_um;
    t.stiffness_x_pN_per_um = o.trap_stiffness_pN_per_um[0];
    t.stiffness_y_pN_per_um = o.trap_stiffness_pN_per_um[1];
    t.stiffness_z_pN_per_um = o.trap_stiffness_pN_per_um[2];
    t.escape_force_pN = o.trap_escape_force_pN;
    return t;
}

void set_trap(otf_session_options* o, const otf_trap_options& t) {
    o->trap_stiffness_pN_per_um[0] = t.stiffness_x_pN_per_um;
    o->trap_stiffness_pN_per_um[1] = t.stiffness_y_pN_per_um;
    o->trap_stiffness_pN_per_um[2] = t.stiffness_z_pN_per_um;
    o->trap_escape_force_pN = t.escape_force_pN;
    o->trap_radius_um = t.radius_um;
    o->trap_temperature_c = t.temperature_c;
    o->trap_height_um = t.height_um;
}

TrapFeedback::TrapFeedback(const otf_session_options& o)
    : trap_(trap_options_of(o)),
      filter_(filter_model(trap_, o)),
      // The hand may get back what it put in, up to the full force over 1 mm of stylus.
      passivity_(o.force_max_N * 1.0),
      cue_(cue_options(o)),
      stale_s_(require_positive("bead_offset_stale_s", o.bead_offset_stale_s)),
      s_max_pN_(trap_.s_max_pN()),
      stiffness_(vec(trap_.stiffness_pN_per_um())),
      steady_(filter_.steady_state(o.period_s)),
      // physics.md section 11: the thermal force's sd, sqrt(k_B T kappa).
      brownian_pN_(std::sqrt(trap_.thermal_energy_pN_um() * stiffness_[0])) {}

bool TrapFeedback::measure(double time_s, const Eigen::Vector3d& offset_um) {
    return filter_.update(time_s, offset_um);
}

Channel TrapFeedback::evaluate(double now_s, double gain_N_per_pN) {
    Channel c;
    if (!filter_.started() || !(now_s - filter_.time_s() <= stale_s_)) return c;
    c.stale = false;
    const Eigen::Vector3d mean = filter_.mean_um();
    c.trap_force_pN = Eigen::Map<const Eigen::Vector3d>(
        trap_.restoring_force_pN({mean[0], mean[1], mean[2]}).data());
    // The hand feels what the trap holds the bead against (an obstacle, the fluid's drag):
    // the reaction -F_trap, kappa d near the centre (Pacoret et al. 2009).
    c.trap_N = -gain_N_per_pN * c.trap_force_pN;
    const double s_ratio = stiffness_.cwiseProduct(mean).norm() / s_max_pN_;
    c.cue_N = cue_.force_N(now_s, mean, s_ratio, &c.cue_started);
    c.warning = cue_.warning();
    return c;
}

}  // namespace otf::feedback
