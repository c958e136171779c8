// otf-teleop's 1 kHz haptic thread: at absolute deadlines on CLOCK_MONOTONIC it reads the
// devices, ticks the session, sends the force and the stage target, and hands the log row
// and the session's events to the ordinary threads. It never waits on them and never
// allocates (everything it fills is reserved before it starts).
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <string>
#include <vector>

#include "otf-teleop/rig.hpp"
#include "otf-teleop/spsc_ring.hpp"
#include "otf-teleop/trial_log.hpp"
#include "otforce/otforce.h"

namespace otf::teleop {

// What the haptic thread publishes for the view.
struct Shown {
    std::atomic<double> trapped[3], force[3];
    void set(const double* t, const double* f) {
        for (int i = 0; i < 3; ++i) trapped[i] = t[i], force[i] = f[i];
    }
};

struct HapticLoop {
    HapticLoop(otf_session* session_, Rig* rig_, TrialLog* log_, Shown* shown_,
               SpscRing<otf_session_event>* to_main_, const std::atomic<bool>* stop_,
               const std::atomic<std::int32_t>* camera_status_)
        : session(session_), rig(rig_), log(log_), shown(shown_), to_main(to_main_), stop(stop_),
          camera_status(camera_status_) {}

    // Set up before the thread starts.
    otf_session* session;
    Rig* rig;
    TrialLog* log;
    Shown* shown;
    SpscRing<otf_session_event>* to_main;
    const std::atomic<bool>* stop;
    const std::atomic<std::int32_t>* camera_status;
    double period_s = 0.001, duration_s = 30, baseline_s = 0;
    bool ask_realtime = true, display_forces = true;

    // Filled by the thread; read once it has been joined.
    bool realtime = false, time_up = false;
    std::vector<double> periods_s, baseline_periods_s;
    std::vector<double> path_t, path_xyz;  // the bead at 100 Hz while engaged
    std::string failure;

    void reserve();
    void run() noexcept;

private:
    void loop();
};

}  // namespace otf::teleop
