// One rig's teleoperation session (otforce/session.h): the camera thread's frames, the
// haptic thread's ticks, the control thread's task, engage and finish, and the outcome.
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/options.hpp"
#include "feedback/offset_ring.hpp"
#include "feedback/trap_feedback.hpp"
#include "otforce/session.h"
#include "scene/scene.hpp"
#include "session/event_queue.hpp"
#include "session/scene_sync.hpp"
#include "session/stage_history.hpp"
#include "teleop/teleop.hpp"
#include "vision/detect.hpp"
#include "vision/frame.hpp"

namespace otf::session {

class Session {
public:
    static otf_session_options defaults();
    static const std::array<FieldSpan, 41>& fields();
    static const std::array<FieldSpan, 17>& input_fields();
    static const std::array<FieldSpan, 11>& output_fields();
    static const std::array<FieldSpan, 8>& event_fields();
    static const std::array<FieldSpan, 33>& summary_fields();

    Session(const Eigen::Vector3d& stage_um, const otf_session_options& options);
    const otf_session_options& options() const { return options_; }

    // The camera thread. Each returns the number of spheres the session knows.
    std::size_t frame(const vision::FrameView& frame, double exposure_s, const double* stage_um);
    std::size_t detections(const std::vector<otf_sphere>& spheres, int width, int height,
                           double exposure_s, const double* stage_um);

    // The control thread.
    void set_binding(std::int32_t trapped_id, std::int32_t anchor_id,
                     std::vector<double> angles_deg, std::size_t site);
    void set_goal(std::int32_t trapped_id, const Eigen::Vector3d& goal_um);
    void request_engage();
    void request_disengage() { disengage_requested_.store(true); }
    void finish(std::int32_t reason);
    otf_session_summary summary() const;
    std::string outcome_text() const;
    void set_device_message(std::int32_t device, const char* message);
    void set_feedback(std::int32_t mode, double gain_N_per_pN);
    // The offset thread (session.h: otf_session_bead_offset).
    void bead_offset(double time_s, const Eigen::Vector3d& offset_um);
    bool pop_event(otf_session_event* out) noexcept { return events_.pop(out); }
    std::vector<KnownSphere> spheres() const { return sync_.spheres(); }
    const std::shared_ptr<Scene>& scene() const { return scene_; }
    Eigen::Vector3d stage_at(double time_s) const { return history_.at(time_s); }

    // The haptic thread.
    void tick(otf_session_output* out, const otf_session_input& in);
    // What a tick that failed with `status` sends: no force, the stage where it was.
    void fail_safe(otf_session_output* out, std::int32_t status);

private:
    std::size_t place(const std::vector<otf_sphere>& spheres, int width, int height,
                      double exposure_s, const double* stage_um);
    // Makes `outcome` the session's, unless it has one; true if this call set it.
    bool conclude(std::int32_t outcome, double time_s);
    void event(std::int32_t kind, double time_s, std::int32_t device = 0, std::int32_t status = 0,
               std::int32_t sphere_id = 0) noexcept;
    void check_binding(double time_s, double dt_s, const otf_teleop_output& out);
    void count(const otf_teleop_output& out, std::uint64_t lost, const Eigen::Vector3d& force);
    // Cuts the force sent where the trap channel would give the hand more energy than it
    // took; true if it did.
    bool control_passivity(otf_teleop_output* tout, const otf_session_input& in, double dt_s,
                           const feedback::Channel& channel);
    // The offsets that came since the last tick, into the filter.
    void take_offsets(double now, const otf_session_input& in);

    otf_session_options options_;
    std::shared_ptr<Scene> scene_;
    Teleop teleop_;
    vision::Detector detector_;  // the camera thread's
    SceneSync sync_;
    StageHistory history_;
    EventQueue events_;
    feedback::TrapFeedback feedback_;  // the tick's
    feedback::OffsetRing offsets_;
    std::atomic<std::int32_t> feedback_mode_;
    std::atomic<double> feedback_gain_N_per_pN_;

    // Set by the control and camera threads, read by the tick.
    std::atomic<bool> engage_requested_{false}, disengage_requested_{false};
    std::atomic<bool> has_task_{false};
    std::atomic<std::int32_t> trapped_id_{0}, anchor_id_{0};
    std::atomic<double> newest_exposure_s_;
    // The outcome: one atomic, so the first to conclude wins (bound and escaped exclude
    // each other); each detail has one writer, which stores it before concluding.
    std::atomic<std::int32_t> outcome_{OTF_OUTCOME_RUNNING};
    std::array<std::atomic<double>, 7> outcome_time_s_;  // by otf_session_outcome
    std::atomic<std::int32_t> failed_device_{0}, failed_status_{0};
    std::atomic<double> first_engage_s_;
    // Counts, written by the tick.
    std::atomic<std::uint64_t> ticks_{0}, trial_ticks_{0}, faulted_ticks_{0}, lost_periods_{0},
        late_ticks_{0}, step_limited_ticks_{0}, frames_{0}, frames_refused_{0};
    std::atomic<double> last_tick_s_, max_force_step_N_{0}, max_tick_gap_s_{0};
    std::atomic<std::uint64_t> bead_offsets_{0}, bead_offsets_refused_{0}, passivity_ticks_{0},
        escape_warnings_{0};
    std::atomic<double> passivity_energy_mJ_{0}, passivity_min_energy_mJ_{0};

    // The tick's own state.
    bool ticked_ = false;
    std::int32_t previous_buttons_ = 0;
    std::uint32_t fault_bits_ = 0;
    double contact_s_ = 0;
    Eigen::Vector3d last_force_N_ = Eigen::Vector3d::Zero();

    mutable std::mutex messages_mutex_;
    std::array<std::string, 4> device_messages_;  // haptic, stage, camera, loop
};

}  // namespace otf::session
