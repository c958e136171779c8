// The escape warning: a short vibration along the bead's offset when the offset enters the
// nonlinear part of the trap's force (physics.md section 11).
#pragma once

#include <Eigen/Core>

namespace otf::feedback {

struct EscapeCueOptions {
    double onset_s_over_s_max;  // |K d| / s_max where the warning starts
    double amplitude_N;
    double frequency_hz;
    double duration_s;
};

class EscapeCue {
public:
    explicit EscapeCue(const EscapeCueOptions& options) : options_(options) {}

    // The cue's force at time_s for the bead at `offset_um` with linear force magnitude
    // s_ratio = |K d| / s_max; zero outside a cue. `started` is set when a cue begins.
    Eigen::Vector3d force_N(double time_s, const Eigen::Vector3d& offset_um, double s_ratio,
                            bool* started);
    bool warning() const { return inside_; }

private:
    EscapeCueOptions options_;
    bool inside_ = false;   // in the nonlinear part (with hysteresis)
    double start_s_ = 0;
    bool playing_ = false;
};

}  // namespace otf::feedback
