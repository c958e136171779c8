// One haptic tick of the teleoperation loop (see otforce/teleop.h).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>

#include "core/options.hpp"
#include "guidance/governor.hpp"
#include "guidance/guidance.hpp"
#include "otforce/teleop.h"

namespace otf {

class Teleop {
public:
    static otf_teleop_options defaults();
    static const std::array<FieldSpan, 7>& fields();
    static const std::array<FieldSpan, 8>& input_fields();
    static const std::array<FieldSpan, 8>& output_fields();

    Teleop(std::shared_ptr<Guidance> guidance, std::shared_ptr<Governor> governor,
           double um_per_mm, const otf_teleop_options& options);

    void engage(const Eigen::Vector3d& stylus_mm, double time_s);
    void disengage();
    // A whole tick into a full-size *out; throws on bad input. `extra_N` (finite) is added
    // to the guidance's force, or shown alone without `guidance_on`, before the total is
    // saturated and step-limited (the session's measured trap force).
    void tick(otf_teleop_output* out, const otf_teleop_input& in,
              const Eigen::Vector3d& extra_N = Eigen::Vector3d::Zero(), bool guidance_on = true);
    // What a tick that failed sends: no force, the stage where it was. Faults the loop.
    void fail_safe(otf_teleop_output* out);

    // The otf_teleop_fault bits a tick with `in` would see: the caller's, the stale
    // devices' and OTF_TELEOP_FAULT_LOOP for a late tick. Changes nothing.
    std::uint32_t faults_of(const otf_teleop_input& in) const;
    bool engaged() const { return engaged_; }
    bool faulted() const { return faulted_; }
    const Eigen::Vector3d& beam_um() const { return beam_um_; }
    const Guidance& guidance() const { return *guidance_; }
    Guidance& guidance() { return *guidance_; }
    const Governor& governor() const { return *governor_; }
    // The guidance's part of the last engaged tick's force, before the sum with extra_N.
    const Eigen::Vector3d& guidance_N() const { return guidance_N_; }
    // A later stage (the session's passivity controller) changed the force sent: the next
    // step limit starts from it. It must lie within max_force_step_N of the previous one.
    void replace_force(const Eigen::Vector3d& force_N) { last_force_N_ = force_N; }
    double max_force_step_N() const { return options_.max_force_step_N; }
    // The lowest height (um above the glass, the coverslip's z = 0) the wanted sphere centre
    // may take: the session's trapped sphere's radius, so that no stylus drift in z, which
    // the camera cannot see, drives the beam into the glass under the bead. -inf: none.
    void set_floor_um(double floor_um) { floor_um_ = floor_um; }

private:
    // Zero force, the stage where it was commanded last.
    void hold(otf_teleop_output* out, std::uint32_t flags);

    std::shared_ptr<Guidance> guidance_;
    std::shared_ptr<Governor> governor_;
    double um_per_mm_;
    otf_teleop_options options_;
    Eigen::Vector3d beam_um_;
    bool engaged_ = false;
    bool faulted_ = false;
    Eigen::Vector3d stylus_origin_mm_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d sphere_origin_um_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d last_force_N_ = Eigen::Vector3d::Zero();  // what the last tick sent
    Eigen::Vector3d guidance_N_ = Eigen::Vector3d::Zero();
    double floor_um_ = -HUGE_VAL;
    double last_time_s_ = 0;      // of the governor's last step
    bool ticked_ = false;         // a tick has happened: last_tick_s_ is set
    double last_tick_s_ = 0;
};

}  // namespace otf
