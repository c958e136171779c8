#include "otf-teleop/haptic_loop.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <ctime>

namespace otf::teleop {

namespace {

void sleep_until(double t) {
    const timespec wake{static_cast<time_t>(t), static_cast<long>((t - std::floor(t)) * 1e9)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr);
}

}  // namespace

void HapticLoop::reserve() {
    periods_s.reserve(static_cast<std::size_t>(duration_s / period_s) + 16);
    baseline_periods_s.reserve(static_cast<std::size_t>(baseline_s / period_s) + 16);
    path_t.reserve(static_cast<std::size_t>(duration_s * 100) + 16);
    path_xyz.reserve(3 * path_t.capacity());
}

void HapticLoop::run() noexcept {
    try {
        loop();
    } catch (const std::exception& e) {
        failure = e.what();
    }
}

void HapticLoop::loop() {
    sched_param param{};
    param.sched_priority = sched_get_priority_max(SCHED_FIFO) / 2;
    realtime = ask_realtime && pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
    // The baseline: the same thread, priority and clock, doing nothing.
    for (double t = monotonic_s(), next = t + period_s, end = t + baseline_s; t < end;) {
        sleep_until(next);
        const double now = monotonic_s();
        baseline_periods_s.push_back(now - t);
        t = now;
        next = std::max(next + period_s, now + 0.5 * period_s);
    }
    const double t0 = monotonic_s();
    double next = t0 + period_s, previous = t0;
    std::int32_t haptic_status = OTF_OK;
    bool engaged = false;
    while (!*stop) {
        sleep_until(next);
        const double now = monotonic_s();
        periods_s.push_back(now - previous);
        next = std::max(next + period_s, now + 0.5 * period_s);  // never a burst to catch up
        previous = now;
        if (now - t0 >= duration_s) {
            time_up = true;
            return;
        }
        const StylusReading stylus = rig->read_stylus();
        const StageReading stage = rig->read_stage();
        otf_session_input in{};
        in.struct_size = sizeof in;
        in.time_s = now;
        in.buttons = stylus.buttons;
        std::copy(stylus.position_mm.data(), stylus.position_mm.data() + 3, in.stylus_mm);
        std::copy(stylus.velocity_mm_s.data(), stylus.velocity_mm_s.data() + 3, in.stylus_velocity_mm_s);
        in.stage_age_s = stage.command_age_s;
        in.stage_measured = stage.measured ? 1 : 0;
        std::copy(stage.measured_um.data(), stage.measured_um.data() + 3, in.stage_measured_um);
        in.stage_measured_age_s = stage.measured_age_s;
        in.haptic_status = stylus.status != OTF_OK ? stylus.status : haptic_status;
        in.stage_status = stage.status;
        in.camera_status = *camera_status;
        if (const auto offset = rig->bead_offset_um()) {
            std::copy(offset->first.data(), offset->first.data() + 3, in.bead_offset_um);
            in.bead_offset_time_s = offset->second;
            in.bead_offset_measured = 1;
        }
        otf_session_output o{};
        o.struct_size = sizeof o;
        otf_session_tick(&o, session, &in);
        engaged = (o.flags & OTF_TELEOP_ENGAGED) != 0;
        otf_session_output displayed = o;  // V: the operator sees, but feels nothing
        if (!display_forces) std::fill(displayed.force_N, displayed.force_N + 3, 0.0);
        haptic_status = rig->display(o, displayed.force_N);
        rig->command_stage(o.stage_target_um);
        const Eigen::Vector3d bead = rig->bead_um(o.trapped_um);
        LogRow row{now - t0, {}, {}, {}, {}, {}, {}, {}, {}, o.flags,
                   static_cast<std::uint32_t>(std::min<std::uint64_t>(o.lost_periods, UINT32_MAX)), 0};
        for (int i = 0; i < 3; ++i) {
            row.stylus_mm[i] = in.stylus_mm[i];
            row.stage_um[i] = o.stage_target_um[i];
            row.trapped_um[i] = o.trapped_um[i];
            row.bead_um[i] = bead[i];
            row.force_N[i] = displayed.force_N[i];
            row.field_N[i] = o.field_N[i];
            row.fixture_N[i] = o.fixture_N[i];
            row.drag_N[i] = o.drag_N[i];
        }
        otf_session_event e;
        std::size_t got = 0;
        while (otf_session_events(&e, 1, &got, session, sizeof e) == OTF_OK && got == 1) {
            if (row.event == 0) row.event = e.kind;
            to_main->push(e);
        }
        log->add(row);
        if (engaged && path_t.size() < path_t.capacity() && (path_t.empty() || row.t_s >= path_t.back() + 0.01)) {
            path_t.push_back(row.t_s);
            path_xyz.insert(path_xyz.end(), bead.data(), bead.data() + 3);
        }
        shown->set(o.trapped_um, displayed.force_N);
        if (o.flags & OTF_SESSION_FINISHED) return;  // bound, escaped, failed or finished
    }
}

}  // namespace otf::teleop
