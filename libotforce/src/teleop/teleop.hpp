// One haptic tick of the teleoperation loop (see otforce/teleop.h).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "core/options.hpp"
#include "guidance/governor.hpp"
#include "guidance/guidance.hpp"
#include "otforce/teleop.h"

namespace otf {

class Teleop {
public:
    static otf_teleop_options defaults();
    static const std::array<FieldSpan, 5>& fields();
    static const std::array<FieldSpan, 8>& input_fields();
    static const std::array<FieldSpan, 8>& output_fields();

    Teleop(Guidance& guidance, Governor& governor, double um_per_mm,
           const otf_teleop_options& options);

    void engage(const Eigen::Vector3d& stylus_mm, double time_s);
    void disengage() { engaged_ = false; }
    // A whole tick into a full-size *out; throws on bad input.
    void tick(otf_teleop_output* out, const otf_teleop_input& in);
    // What a tick that failed sends: no force, the stage where it was. Faults the loop.
    void fail_safe(otf_teleop_output* out);

private:
    bool stale(const otf_teleop_input& in) const;
    // Zero force, the stage where it was commanded last.
    void hold(otf_teleop_output* out, std::uint32_t flags) const;

    Guidance& guidance_;
    Governor& governor_;
    double um_per_mm_;
    otf_teleop_options options_;
    Eigen::Vector3d beam_um_;
    bool engaged_ = false;
    bool faulted_ = false;
    Eigen::Vector3d stylus_origin_mm_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d sphere_origin_um_ = Eigen::Vector3d::Zero();
    double last_time_s_ = 0;
};

}  // namespace otf
