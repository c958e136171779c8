#include "feedback/escape_cue.hpp"

#include <cmath>

#include "core/constants.hpp"

namespace otf::feedback {

namespace {
// Leaving needs the offset 10 % back inside, so a bead sitting on the edge does not buzz
// on every thermal kick.
constexpr double hysteresis = 0.9;
}  // namespace

Eigen::Vector3d EscapeCue::force_N(double time_s, const Eigen::Vector3d& offset_um, double s_ratio,
                                   bool* started) {
    *started = false;
    if (!inside_ && s_ratio >= options_.onset_s_over_s_max) {
        inside_ = true;
        playing_ = true;
        start_s_ = time_s;
        *started = true;
    } else if (inside_ && s_ratio < hysteresis * options_.onset_s_over_s_max) {
        inside_ = false;
    }
    const double t = time_s - start_s_;
    if (!playing_ || t >= options_.duration_s || t < 0) {
        playing_ = false;
        return Eigen::Vector3d::Zero();
    }
    const double norm = offset_um.norm();
    if (!(norm > 0)) return Eigen::Vector3d::Zero();
    // A sine that starts at zero, so the cue's first step is small (the step limit).
    return options_.amplitude_N * std::sin(2 * constants::pi * options_.frequency_hz * t) *
           (offset_um / norm);
}

}  // namespace otf::feedback
