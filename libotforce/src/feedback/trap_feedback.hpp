// The session's trap-force channel (otforce/session.h, "Measured trap force"): measured
// bead offsets in, the force for the hand out, through the Kalman filter, the trap model,
// the passivity controller and the escape cue (physics.md section 11).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "feedback/bead_filter.hpp"
#include "feedback/escape_cue.hpp"
#include "feedback/passivity.hpp"
#include "otforce/session.h"
#include "trap/trap_model.hpp"

namespace otf::feedback {

// One tick of the channel, not yet booked.
struct Channel {
    Eigen::Vector3d trap_force_pN = Eigen::Vector3d::Zero();  // the optical force on the bead
    Eigen::Vector3d trap_N = Eigen::Vector3d::Zero();         // gain x the reaction
    Eigen::Vector3d cue_N = Eigen::Vector3d::Zero();
    bool stale = true;
    bool warning = false;
    bool cue_started = false;
    Eigen::Vector3d force_N() const { return trap_N + cue_N; }
};

class TrapFeedback {
public:
    // Throws on options it cannot use (the session refuses them).
    explicit TrapFeedback(const otf_session_options& options);

    // One measured offset; false if the filter refused it.
    bool measure(double time_s, const Eigen::Vector3d& offset_um);
    // The channel at time now_s.
    Channel evaluate(double now_s, double gain_N_per_pN);
    PassivityController& passivity() { return passivity_; }
    const PassivityController& passivity() const { return passivity_; }
    const FilterSteadyState& steady_state() const { return steady_; }
    double brownian_force_pN() const { return brownian_pN_; }

private:
    trap::TrapModel trap_;
    BeadFilter filter_;
    PassivityController passivity_;
    EscapeCue cue_;
    double stale_s_;
    double s_max_pN_;
    Eigen::Vector3d stiffness_;
    FilterSteadyState steady_;
    double brownian_pN_;
};

// The session options' trap as a trap model's options (otforce/trap.h), and back.
otf_trap_options trap_options_of(const otf_session_options& options);
void set_trap(otf_session_options* options, const otf_trap_options& trap);

}  // namespace otf::feedback
