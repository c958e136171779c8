#include "feedback/passivity.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace otf::feedback {

PassivityController::PassivityController(double reservoir_mJ)
    : reservoir_mJ_(require_non_negative("reservoir_mJ", reservoir_mJ)) {}

// Hannaford and Ryu 2002, eqs. 9 and 15 for an impedance display: the observer is the
// energy that flowed into the channel from the hand, E_n = E_{n-1} - f_n . v_n dt (the
// device's force f does work f . v on the hand). Where f . v dt would take E below zero,
// the controller adds the damping alpha = (f . v - E / dt) / |v|^2 along v, which takes
// out exactly the excess: f' . v dt = E, and |f'| <= |f| since only the part of f along v
// shrinks, and never past zero. Here f' moves from f along -v only as far as the step
// limit allows; what it cannot take out this tick stays in E (below zero) for the next.
Eigen::Vector3d PassivityController::controlled(const Eigen::Vector3d& force_N,
                                                const Eigen::Vector3d& unobserved_N,
                                                const Eigen::Vector3d& previous_N,
                                                double max_step_N,
                                                const Eigen::Vector3d& velocity_mm_s,
                                                double dt_s) const {
    const double speed = velocity_mm_s.norm();
    if (!(dt_s > 0) || !(speed > 0)) return force_N;  // no motion: no energy flows
    const Eigen::Vector3d along = velocity_mm_s / speed;
    const double power = (force_N - unobserved_N).dot(velocity_mm_s);  // mW into the hand
    const double allowed = std::max(0.0, energy_mJ_) / dt_s;
    if (power <= allowed) return force_N;
    double cut = (power - allowed) / speed;  // N along -v
    // The step limit: |force - cut along - previous| <= max_step, solved for the cut.
    const Eigen::Vector3d from_previous = force_N - previous_N;
    const double b = from_previous.dot(along);
    const double disc = b * b - from_previous.squaredNorm() + max_step_N * max_step_N;
    cut = std::min(cut, disc > 0 ? b + std::sqrt(disc) : 0.0);
    // |force - cut along| <= |force| while cut <= 2 force . along: never above the cap.
    cut = std::min(cut, 2.0 * force_N.dot(along));
    return force_N - std::max(0.0, cut) * along;
}

void PassivityController::commit(const Eigen::Vector3d& channel_N,
                                 const Eigen::Vector3d& velocity_mm_s, double dt_s) {
    if (!(dt_s > 0)) return;
    energy_mJ_ = std::min(reservoir_mJ_, energy_mJ_ - channel_N.dot(velocity_mm_s) * dt_s);
    min_energy_mJ_ = std::min(min_energy_mJ_, energy_mJ_);
}

}  // namespace otf::feedback
