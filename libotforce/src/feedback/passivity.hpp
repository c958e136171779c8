// A time-domain passivity observer and controller on one force channel of a haptic
// display (Hannaford and Ryu, IEEE Trans. Robot. Autom. 18(1), 1-10 (2002); physics.md
// section 11).
#pragma once

#include <Eigen/Core>

namespace otf::feedback {

class PassivityController {
public:
    // reservoir_mJ caps the energy the channel may hold for later (N mm): a spring the hand
    // compressed gives back at most this much.
    explicit PassivityController(double reservoir_mJ);

    // The force to send instead of force_N, of which unobserved_N is not the channel's (the
    // guidance, the open-loop cue), for the stylus moving at velocity_mm_s over dt_s: the
    // channel's part along the velocity cut just enough that the channel never puts more
    // energy into the hand than the hand has put into it, but never more than keeps the
    // force within max_step_N of previous_N (the step limit stays). Never larger than
    // force_N. Changes nothing until commit().
    Eigen::Vector3d controlled(const Eigen::Vector3d& force_N, const Eigen::Vector3d& unobserved_N,
                               const Eigen::Vector3d& previous_N, double max_step_N,
                               const Eigen::Vector3d& velocity_mm_s, double dt_s) const;
    // Books the energy of the channel's force that was sent during dt_s at that velocity.
    void commit(const Eigen::Vector3d& channel_N, const Eigen::Vector3d& velocity_mm_s, double dt_s);

    double energy_mJ() const { return energy_mJ_; }
    double min_energy_mJ() const { return min_energy_mJ_; }

private:
    double reservoir_mJ_;
    double energy_mJ_ = 0;
    double min_energy_mJ_ = 0;
};

}  // namespace otf::feedback
