#include "session/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "guidance/governor.hpp"
#include "guidance/guidance.hpp"

namespace otf::session {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t event_capacity = 1024;
// The devices of otf_teleop_fault, in bit order, for messages.
constexpr std::uint32_t device_bits[4] = {OTF_TELEOP_FAULT_HAPTIC, OTF_TELEOP_FAULT_STAGE,
                                          OTF_TELEOP_FAULT_CAMERA, OTF_TELEOP_FAULT_LOOP};
constexpr const char* device_names[4] = {"haptic device", "stage", "camera", "haptic loop"};

int device_index(std::int32_t device) {
    for (int k = 0; k < 4; ++k)
        if (static_cast<std::uint32_t>(device) == device_bits[k]) return k;
    throw Error(OTF_E_INVALID_ARG, "device " + std::to_string(device) +
                                       " is not an otf_teleop_fault bit (1, 2, 4 or 8)");
}

void require_feedback(std::int32_t mode, double gain_N_per_pN) {
    if (mode != OTF_FEEDBACK_GUIDANCE && mode != OTF_FEEDBACK_TRAP && mode != OTF_FEEDBACK_BOTH)
        throw Error(OTF_E_INVALID_ARG, "feedback mode " + std::to_string(mode) +
                                           " is not an otf_feedback_mode (0, 1 or 2)");
    require_non_negative("feedback_gain_N_per_pN", gain_N_per_pN);
}

const otf_session_options& validated(const otf_session_options& o) {
    require_positive("pixel_size_um", o.pixel_size_um);
    require_positive("um_per_mm", o.um_per_mm);
    require_positive("period_s", o.period_s);
    require_positive("bind_contact_s", o.bind_contact_s);
    require_positive("max_latency_s", o.max_latency_s);
    require_positive("trap_capture_um", o.trap_capture_um);
    require_positive("reacquire_um", o.reacquire_um);
    require_non_negative("max_faulted_share", o.max_faulted_share);
    if (o.max_faulted_share > 1) throw Error(OTF_E_DOMAIN, "max_faulted_share must be at most 1");
    if (o.confirm_frames < 1 || o.confirm_frames > 1000)
        throw Error(OTF_E_DOMAIN, "confirm_frames must be 1 to 1000");
    if (o.max_missed_frames < 1 || o.max_missed_frames > 10000)
        throw Error(OTF_E_DOMAIN, "max_missed_frames must be 1 to 10000");
    if (o.escape_missed_frames < 1 || o.escape_missed_frames > o.max_missed_frames)
        throw Error(OTF_E_DOMAIN, "escape_missed_frames must be 1 to max_missed_frames");
    if (o.reserved0 != 0) throw Error(OTF_E_INVALID_ARG, "reserved0 must be zero");
    if (o.reserved1 != 0) throw Error(OTF_E_INVALID_ARG, "reserved1 must be zero");
    require_feedback(o.feedback_mode, o.feedback_gain_N_per_pN);
    return o;
}

std::shared_ptr<Guidance> guidance_of(const std::shared_ptr<Scene>& scene, const otf_session_options& o) {
    otf_guidance_options g = Guidance::defaults();
    g.force_max_N = o.force_max_N;
    g.damping_N_s_per_mm = o.damping_N_s_per_mm;
    g.device_max_damping_N_s_per_mm = o.device_max_damping_N_s_per_mm;
    return std::make_shared<Guidance>(scene->store(), 1.0 / o.um_per_mm, g);
}

std::shared_ptr<Governor> governor_of(const Eigen::Vector3d& stage_um, const otf_session_options& o) {
    otf_governor_options g = Governor::defaults();
    g.max_speed_um_s = o.max_speed_um_s;
    std::copy(o.travel_min_um, o.travel_min_um + 3, g.travel_min_um);
    std::copy(o.travel_max_um, o.travel_max_um + 3, g.travel_max_um);
    return std::make_shared<Governor>(stage_um, g);
}

otf_teleop_options teleop_options(const otf_session_options& o) {
    otf_teleop_options t = Teleop::defaults();
    std::copy(o.beam_camera_um, o.beam_camera_um + 3, t.beam_camera_um);
    t.haptic_stale_s = o.haptic_stale_s;
    t.stage_stale_s = o.stage_stale_s;
    t.camera_stale_s = o.camera_stale_s;
    t.max_force_step_N = o.max_force_step_N;
    t.max_tick_gap_s = o.max_tick_gap_s;
    return t;
}

otf_vision_options vision_options(const otf_session_options& o) {
    otf_vision_options v = vision::Detector::defaults();
    v.pixel_size_um = o.pixel_size_um;
    return v;
}

SyncOptions sync_options(const otf_session_options& o) {
    return {o.pixel_size_um, o.trap_capture_um, o.reacquire_um, o.confirm_frames,
            o.escape_missed_frames, o.max_missed_frames};
}

}  // namespace

otf_session_options Session::defaults() {
    otf_session_options o{};
    o.struct_size = sizeof o;
    o.engage_buttons = 1;
    std::fill(o.beam_camera_um, o.beam_camera_um + 3, nan);  // required (session.h)
    o.pixel_size_um = constants::pixel_size_um;
    o.um_per_mm = constants::sample_um_per_haptic_mm;
    const otf_governor_options g = Governor::defaults();
    std::copy(g.travel_min_um, g.travel_min_um + 3, o.travel_min_um);
    std::copy(g.travel_max_um, g.travel_max_um + 3, o.travel_max_um);
    o.max_speed_um_s = g.max_speed_um_s;
    o.force_max_N = constants::force_max_N;
    o.damping_N_s_per_mm = constants::paper_damping_N_s_per_mm;
    o.device_max_damping_N_s_per_mm = constants::omni_max_damping_N_s_per_mm;
    const otf_teleop_options t = Teleop::defaults();
    o.haptic_stale_s = t.haptic_stale_s;
    o.stage_stale_s = t.stage_stale_s;
    o.camera_stale_s = t.camera_stale_s;
    o.period_s = 0.001;  // physics.md section 10: haptic rendering at 1 kHz
    o.max_force_step_N = t.max_force_step_N;
    o.max_tick_gap_s = t.max_tick_gap_s;
    o.max_faulted_share = 0.05;
    // The simulated specimen's rule, after the paper's "light pushing" (section 8.2).
    o.bind_contact_s = 0.05;
    o.max_latency_s = 1.0;
    // Under the drag of v_max the bead sits up to s_max / kappa from the beam (physics.md
    // section 6; about 0.5 um at 10 pN/um): 1 um leaves room for that and the camera's error.
    o.trap_capture_um = 1.0;
    // Free spheres diffuse about 1 um in 10 s near the glass; two spheres cannot be closer
    // than a diameter (3-4 um).
    o.reacquire_um = 2.0;
    o.confirm_frames = 2;
    o.escape_missed_frames = 2;
    o.max_missed_frames = 5;
    // Measured trap force (session.h): off, as in the paper. The trap of otforce/trap.h.
    o.feedback_mode = OTF_FEEDBACK_GUIDANCE;
    // The escape force (3.3 pN) then reaches 1.3 N, inside the 2 N cap with room for the
    // guidance.
    o.feedback_gain_N_per_pN = 0.4;
    feedback::set_trap(&o, trap::TrapModel::defaults());
    // A camera's sub-pixel centroid in a 64 x 64 region (a quadrant photodiode does better).
    o.detector_noise_um = 0.005;
    // physics.md section 11: the filter's delay and its leftover thermal noise.
    o.trap_force_drift_pN_per_sqrt_s = 1.0;
    o.bead_offset_stale_s = 0.02;
    o.escape_warning_nonlinearity = 0.1;
    // Felt well below the hand's 250 Hz peak sensitivity, but within the step limit at
    // 1 kHz: 2 pi 40 Hz 0.15 N 1 ms = 0.038 N per tick (max_force_step_N 0.05).
    o.escape_cue_amplitude_N = 0.15;
    o.escape_cue_frequency_hz = 40.0;
    o.escape_cue_duration_s = 0.15;
    return o;
}

const std::array<FieldSpan, 41>& Session::fields() {
    static const std::array<FieldSpan, 41> table = {
        OTF_FIELD(otf_session_options, struct_size),
        OTF_FIELD(otf_session_options, engage_buttons),
        OTF_FIELD(otf_session_options, beam_camera_um),
        OTF_FIELD(otf_session_options, pixel_size_um),
        OTF_FIELD(otf_session_options, um_per_mm),
        OTF_FIELD(otf_session_options, travel_min_um),
        OTF_FIELD(otf_session_options, travel_max_um),
        OTF_FIELD(otf_session_options, max_speed_um_s),
        OTF_FIELD(otf_session_options, force_max_N),
        OTF_FIELD(otf_session_options, damping_N_s_per_mm),
        OTF_FIELD(otf_session_options, device_max_damping_N_s_per_mm),
        OTF_FIELD(otf_session_options, haptic_stale_s),
        OTF_FIELD(otf_session_options, stage_stale_s),
        OTF_FIELD(otf_session_options, camera_stale_s),
        OTF_FIELD(otf_session_options, period_s),
        OTF_FIELD(otf_session_options, max_force_step_N),
        OTF_FIELD(otf_session_options, max_tick_gap_s),
        OTF_FIELD(otf_session_options, max_faulted_share),
        OTF_FIELD(otf_session_options, bind_contact_s),
        OTF_FIELD(otf_session_options, max_latency_s),
        OTF_FIELD(otf_session_options, trap_capture_um),
        OTF_FIELD(otf_session_options, reacquire_um),
        OTF_FIELD(otf_session_options, confirm_frames),
        OTF_FIELD(otf_session_options, escape_missed_frames),
        OTF_FIELD(otf_session_options, max_missed_frames),
        OTF_FIELD(otf_session_options, reserved0),
        OTF_FIELD(otf_session_options, feedback_mode),
        OTF_FIELD(otf_session_options, reserved1),
        OTF_FIELD(otf_session_options, feedback_gain_N_per_pN),
        OTF_FIELD(otf_session_options, trap_stiffness_pN_per_um),
        OTF_FIELD(otf_session_options, trap_escape_force_pN),
        OTF_FIELD(otf_session_options, trap_radius_um),
        OTF_FIELD(otf_session_options, trap_temperature_c),
        OTF_FIELD(otf_session_options, trap_height_um),
        OTF_FIELD(otf_session_options, detector_noise_um),
        OTF_FIELD(otf_session_options, trap_force_drift_pN_per_sqrt_s),
        OTF_FIELD(otf_session_options, bead_offset_stale_s),
        OTF_FIELD(otf_session_options, escape_warning_nonlinearity),
        OTF_FIELD(otf_session_options, escape_cue_amplitude_N),
        OTF_FIELD(otf_session_options, escape_cue_frequency_hz),
        OTF_FIELD(otf_session_options, escape_cue_duration_s),
    };
    return table;
}

const std::array<FieldSpan, 17>& Session::input_fields() {
    static const std::array<FieldSpan, 17> table = {
        OTF_FIELD(otf_session_input, struct_size),
        OTF_FIELD(otf_session_input, buttons),
        OTF_FIELD(otf_session_input, time_s),
        OTF_FIELD(otf_session_input, stylus_mm),
        OTF_FIELD(otf_session_input, stylus_velocity_mm_s),
        OTF_FIELD(otf_session_input, haptic_age_s),
        OTF_FIELD(otf_session_input, stage_age_s),
        OTF_FIELD(otf_session_input, stage_measured_um),
        OTF_FIELD(otf_session_input, stage_measured_age_s),
        OTF_FIELD(otf_session_input, stage_measured),
        OTF_FIELD(otf_session_input, haptic_status),
        OTF_FIELD(otf_session_input, stage_status),
        OTF_FIELD(otf_session_input, camera_status),
        OTF_FIELD(otf_session_input, bead_offset_um),
        OTF_FIELD(otf_session_input, bead_offset_time_s),
        OTF_FIELD(otf_session_input, bead_offset_measured),
        OTF_FIELD(otf_session_input, reserved0),
    };
    return table;
}

const std::array<FieldSpan, 11>& Session::output_fields() {
    static const std::array<FieldSpan, 11> table = {
        OTF_FIELD(otf_session_output, struct_size),  OTF_FIELD(otf_session_output, flags),
        OTF_FIELD(otf_session_output, force_N),      OTF_FIELD(otf_session_output, stage_target_um),
        OTF_FIELD(otf_session_output, trapped_um),   OTF_FIELD(otf_session_output, field_N),
        OTF_FIELD(otf_session_output, fixture_N),    OTF_FIELD(otf_session_output, drag_N),
        OTF_FIELD(otf_session_output, lost_periods),
        OTF_FIELD(otf_session_output, trap_force_pN), OTF_FIELD(otf_session_output, feedback_N),
    };
    return table;
}

const std::array<FieldSpan, 8>& Session::event_fields() {
    static const std::array<FieldSpan, 8> table = {
        OTF_FIELD(otf_session_event, struct_size), OTF_FIELD(otf_session_event, kind),
        OTF_FIELD(otf_session_event, device),      OTF_FIELD(otf_session_event, status),
        OTF_FIELD(otf_session_event, sphere_id),   OTF_FIELD(otf_session_event, reserved0),
        OTF_FIELD(otf_session_event, time_s),      OTF_FIELD(otf_session_event, sequence),
    };
    return table;
}

const std::array<FieldSpan, 33>& Session::summary_fields() {
    static const std::array<FieldSpan, 33> table = {
        OTF_FIELD(otf_session_summary, struct_size),
        OTF_FIELD(otf_session_summary, outcome),
        OTF_FIELD(otf_session_summary, valid),
        OTF_FIELD(otf_session_summary, invalid_reasons),
        OTF_FIELD(otf_session_summary, failed_device),
        OTF_FIELD(otf_session_summary, failed_status),
        OTF_FIELD(otf_session_summary, trapped_id),
        OTF_FIELD(otf_session_summary, anchor_id),
        OTF_FIELD(otf_session_summary, ticks),
        OTF_FIELD(otf_session_summary, trial_ticks),
        OTF_FIELD(otf_session_summary, faulted_ticks),
        OTF_FIELD(otf_session_summary, lost_periods),
        OTF_FIELD(otf_session_summary, late_ticks),
        OTF_FIELD(otf_session_summary, step_limited_ticks),
        OTF_FIELD(otf_session_summary, frames),
        OTF_FIELD(otf_session_summary, frames_refused),
        OTF_FIELD(otf_session_summary, events_dropped),
        OTF_FIELD(otf_session_summary, first_engage_s),
        OTF_FIELD(otf_session_summary, outcome_s),
        OTF_FIELD(otf_session_summary, last_tick_s),
        OTF_FIELD(otf_session_summary, faulted_share),
        OTF_FIELD(otf_session_summary, max_faulted_share),
        OTF_FIELD(otf_session_summary, max_force_step_N),
        OTF_FIELD(otf_session_summary, max_tick_gap_s),
        OTF_FIELD(otf_session_summary, bead_offsets),
        OTF_FIELD(otf_session_summary, bead_offsets_refused),
        OTF_FIELD(otf_session_summary, passivity_ticks),
        OTF_FIELD(otf_session_summary, escape_warnings),
        OTF_FIELD(otf_session_summary, filter_delay_s),
        OTF_FIELD(otf_session_summary, filter_noise_pN),
        OTF_FIELD(otf_session_summary, brownian_force_pN),
        OTF_FIELD(otf_session_summary, passivity_energy_mJ),
        OTF_FIELD(otf_session_summary, passivity_min_energy_mJ),
    };
    return table;
}

Session::Session(const Eigen::Vector3d& stage_um, const otf_session_options& options)
    : options_(validated(options)),
      scene_(std::make_shared<Scene>(Scene::defaults())),
      teleop_(guidance_of(scene_, options), governor_of(stage_um, options), options.um_per_mm,
              teleop_options(options)),
      detector_(vision_options(options)),
      sync_(scene_, sync_options(options)),
      history_(stage_um),
      events_(event_capacity),
      feedback_(options_),
      feedback_mode_(options_.feedback_mode),
      feedback_gain_N_per_pN_(options_.feedback_gain_N_per_pN),
      newest_exposure_s_(nan),
      first_engage_s_(nan),
      last_tick_s_(nan) {
    for (auto& t : outcome_time_s_) t.store(nan);
}

// --- the camera thread ------------------------------------------------------------------

std::size_t Session::frame(const vision::FrameView& frame, double exposure_s, const double* stage_um) {
    try {
        detector_.detect(frame);
    } catch (...) {
        frames_refused_.fetch_add(1, std::memory_order_relaxed);
        throw;
    }
    return place(detector_.spheres(), frame.width, frame.height, exposure_s, stage_um);
}

std::size_t Session::detections(const std::vector<otf_sphere>& spheres, int width, int height,
                                double exposure_s, const double* stage_um) {
    return place(spheres, width, height, exposure_s, stage_um);
}

std::size_t Session::place(const std::vector<otf_sphere>& spheres, int width, int height,
                           double exposure_s, const double* stage_um) {
    FrameChange change;
    try {
        require_finite("exposure_time_s", exposure_s);
        if (width < 1 || height < 1 || width > 65536 || height > 65536)
            throw Error(OTF_E_INVALID_ARG, "width and height must be 1 to 65536 pixels");
        if (const std::optional<double> newest = history_.newest_command_s()) {
            const double late = *newest - exposure_s;
            if (late > options_.max_latency_s)
                throw Error(OTF_E_DOMAIN, "the frame was exposed " + std::to_string(late) +
                                              " s before the newest tick, more than max_latency_s");
            if (-late > options_.max_latency_s)
                throw Error(OTF_E_DOMAIN, "the frame was exposed " + std::to_string(-late) +
                                              " s after the newest tick: are its times on "
                                              "CLOCK_MONOTONIC, as the ticks' are?");
        }
        Eigen::Vector3d stage;
        const bool given = stage_um != nullptr && !std::isnan(stage_um[0]) &&
                           !std::isnan(stage_um[1]) && !std::isnan(stage_um[2]);
        if (given) {
            stage = Eigen::Map<const Eigen::Vector3d>(stage_um);
            if (!stage.allFinite()) throw Error(OTF_E_INVALID_ARG, "stage_um holds an Inf");
        } else {
            stage = history_.at(exposure_s);
        }
        change = sync_.apply(spheres, width, height, stage,
                             Eigen::Map<const Eigen::Vector3d>(options_.beam_camera_um));
    } catch (...) {
        frames_refused_.fetch_add(1, std::memory_order_relaxed);
        throw;
    }
    frames_.fetch_add(1, std::memory_order_relaxed);
    double newest = newest_exposure_s_.load();
    while (!(newest >= exposure_s) && !newest_exposure_s_.compare_exchange_weak(newest, exposure_s)) {
    }
    for (std::int32_t id : change.added) event(OTF_EVENT_SPHERE_ADDED, exposure_s, 0, 0, id);
    for (std::int32_t id : change.lost) event(OTF_EVENT_SPHERE_LOST, exposure_s, 0, 0, id);
    if (change.escaped) {
        outcome_time_s_[OTF_OUTCOME_ESCAPED].store(exposure_s);
        if (conclude(OTF_OUTCOME_ESCAPED, exposure_s))
            event(OTF_EVENT_ESCAPED, exposure_s, 0, 0, change.trapped_id);
    }
    return sync_.count();
}

// --- the control thread -----------------------------------------------------------------

void Session::set_binding(std::int32_t trapped_id, std::int32_t anchor_id,
                          std::vector<double> angles_deg, std::size_t site) {
    trapped_id_.store(sync_.set_binding(trapped_id, anchor_id, std::move(angles_deg), site));
    anchor_id_.store(anchor_id);
    has_task_.store(true, std::memory_order_release);
}

void Session::set_goal(std::int32_t trapped_id, const Eigen::Vector3d& goal_um) {
    if (!goal_um.allFinite()) throw Error(OTF_E_INVALID_ARG, "goal_um holds a NaN or Inf");
    // The stage at s puts the sphere at beam - s (teleop.h): the goal must be one of those.
    const Eigen::Vector3d beam = Eigen::Map<const Eigen::Vector3d>(options_.beam_camera_um);
    const Eigen::Vector3d lo = beam - Eigen::Map<const Eigen::Vector3d>(options_.travel_max_um);
    const Eigen::Vector3d hi = beam - Eigen::Map<const Eigen::Vector3d>(options_.travel_min_um);
    for (int i = 0; i < 3; ++i)
        if (goal_um[i] < lo[i] || goal_um[i] > hi[i]) {
            char text[200];
            std::snprintf(text, sizeof text,
                          "goal_um[%d] is %g um; the stage's travel can take the sphere only to "
                          "%g .. %g um",
                          i, goal_um[i], lo[i], hi[i]);
            throw Error(OTF_E_DOMAIN, text);
        }
    trapped_id_.store(sync_.set_goal(trapped_id, goal_um));
    has_task_.store(true, std::memory_order_release);
}

void Session::request_engage() {
    if (outcome_.load() != OTF_OUTCOME_RUNNING)
        throw Error(OTF_E_FAULTED, "the session has ended (" + outcome_text() + "); start a new one");
    if (!has_task_.load()) throw Error(OTF_E_INVALID_ARG, "the session has no task to engage");
    engage_requested_.store(true, std::memory_order_release);
}

void Session::finish(std::int32_t reason) {
    if (reason != OTF_FINISH_TIME_LIMIT && reason != OTF_FINISH_INTERRUPTED)
        throw Error(OTF_E_INVALID_ARG, "reason " + std::to_string(reason) +
                                           " is not an otf_session_finish_reason");
    const std::int32_t outcome = std::isnan(first_engage_s_.load()) ? OTF_OUTCOME_NEVER_RAN
                                 : reason == OTF_FINISH_TIME_LIMIT   ? OTF_OUTCOME_TIME_LIMIT
                                                                     : OTF_OUTCOME_INTERRUPTED;
    const double at = last_tick_s_.load();
    outcome_time_s_[static_cast<std::size_t>(outcome)].store(at);
    conclude(outcome, at);
}

bool Session::conclude(std::int32_t outcome, double time_s) {
    std::int32_t running = OTF_OUTCOME_RUNNING;
    if (!outcome_.compare_exchange_strong(running, outcome)) return false;
    event(OTF_EVENT_FINISHED, time_s, 0, outcome);
    return true;
}

void Session::event(std::int32_t kind, double time_s, std::int32_t device, std::int32_t status,
                    std::int32_t sphere_id) noexcept {
    otf_session_event e{};
    e.kind = kind;
    e.device = device;
    e.status = status;
    e.sphere_id = sphere_id;
    e.time_s = time_s;
    events_.push(e);
}

otf_session_summary Session::summary() const {
    otf_session_summary s{};
    s.struct_size = sizeof s;
    s.outcome = outcome_.load();
    if (s.outcome == OTF_OUTCOME_DEVICE_FAILURE) {
        s.failed_device = failed_device_.load();
        s.failed_status = failed_status_.load();
    }
    s.trapped_id = trapped_id_.load();
    s.anchor_id = anchor_id_.load();
    s.ticks = ticks_.load();
    s.trial_ticks = trial_ticks_.load();
    s.faulted_ticks = faulted_ticks_.load();
    s.lost_periods = lost_periods_.load();
    s.late_ticks = late_ticks_.load();
    s.step_limited_ticks = step_limited_ticks_.load();
    s.frames = frames_.load();
    s.frames_refused = frames_refused_.load();
    s.events_dropped = events_.dropped();
    s.first_engage_s = first_engage_s_.load();
    s.outcome_s = outcome_time_s_[static_cast<std::size_t>(s.outcome)].load();
    s.last_tick_s = last_tick_s_.load();
    s.faulted_share = s.trial_ticks > 0 ? static_cast<double>(s.faulted_ticks) /
                                              static_cast<double>(s.trial_ticks)
                                        : 0.0;
    s.max_faulted_share = options_.max_faulted_share;
    s.max_force_step_N = max_force_step_N_.load();
    s.max_tick_gap_s = max_tick_gap_s_.load();
    s.bead_offsets = bead_offsets_.load();
    s.bead_offsets_refused = bead_offsets_refused_.load();
    s.passivity_ticks = passivity_ticks_.load();
    s.escape_warnings = escape_warnings_.load();
    s.filter_delay_s = feedback_.steady_state().delay_s;  // set at construction
    s.filter_noise_pN = feedback_.steady_state().noise_pN;
    s.brownian_force_pN = feedback_.brownian_force_pN();
    s.passivity_energy_mJ = passivity_energy_mJ_.load();
    s.passivity_min_energy_mJ = passivity_min_energy_mJ_.load();
    switch (s.outcome) {
        case OTF_OUTCOME_RUNNING: s.invalid_reasons |= OTF_INVALID_RUNNING; break;
        case OTF_OUTCOME_NEVER_RAN: s.invalid_reasons |= OTF_INVALID_NEVER_RAN; break;
        case OTF_OUTCOME_DEVICE_FAILURE: s.invalid_reasons |= OTF_INVALID_DEVICE_LOST; break;
        case OTF_OUTCOME_INTERRUPTED: s.invalid_reasons |= OTF_INVALID_INTERRUPTED; break;
        default: break;
    }
    if (s.faulted_share > options_.max_faulted_share) s.invalid_reasons |= OTF_INVALID_FAULTED_SHARE;
    s.valid = s.invalid_reasons == 0 ? 1 : 0;
    return s;
}

std::string Session::outcome_text() const {
    switch (outcome_.load()) {
        case OTF_OUTCOME_RUNNING: return "running";
        case OTF_OUTCOME_NEVER_RAN: return "never ran";
        case OTF_OUTCOME_BOUND: return "bound";
        case OTF_OUTCOME_ESCAPED: return "escaped";
        case OTF_OUTCOME_TIME_LIMIT: return "time limit";
        case OTF_OUTCOME_INTERRUPTED: return "interrupted";
        default: break;
    }
    const int k = device_index(failed_device_.load());
    std::string message;
    {
        std::lock_guard<std::mutex> lock(messages_mutex_);
        message = device_messages_[static_cast<std::size_t>(k)];
    }
    if (message.empty()) message = otf_strerror(failed_status_.load());
    return std::string("device failure: ") + device_names[k] + ": " + message;
}

void Session::set_device_message(std::int32_t device, const char* message) {
    const int k = device_index(device);
    std::string text(message, strnlen(message, 255));
    std::lock_guard<std::mutex> lock(messages_mutex_);
    device_messages_[static_cast<std::size_t>(k)] = std::move(text);
}

void Session::set_feedback(std::int32_t mode, double gain_N_per_pN) {
    require_feedback(mode, gain_N_per_pN);
    feedback_gain_N_per_pN_.store(gain_N_per_pN);
    feedback_mode_.store(mode);
}

void Session::bead_offset(double time_s, const Eigen::Vector3d& offset_um) {
    if (!std::isfinite(time_s) || !offset_um.allFinite()) {
        bead_offsets_refused_.fetch_add(1, std::memory_order_relaxed);
        throw Error(OTF_E_INVALID_ARG, "the bead offset or its time is not finite");
    }
    if (!offsets_.push({time_s, {offset_um[0], offset_um[1], offset_um[2]}}))
        bead_offsets_refused_.fetch_add(1, std::memory_order_relaxed);  // 64 waiting: dropped
}

// --- the haptic thread ------------------------------------------------------------------

void Session::take_offsets(double now, const otf_session_input& in) {
    auto take = [&](double time_s, const double* xyz) {
        // One from the future (another clock) would lock out every true one after it.
        const bool ok = time_s <= now + options_.period_s &&
                        feedback_.measure(time_s, Eigen::Map<const Eigen::Vector3d>(xyz));
        (ok ? bead_offsets_ : bead_offsets_refused_).fetch_add(1, std::memory_order_relaxed);
    };
    feedback::TimedOffset queued;
    while (offsets_.pop(&queued)) take(queued.time_s, queued.offset_um);
    if (in.bead_offset_measured != 0) take(in.bead_offset_time_s, in.bead_offset_um);
}

void Session::tick(otf_session_output* out, const otf_session_input& in) {
    const double now = require_finite("time_s", in.time_s);
    // Lost periods: the periods that passed without a tick (session.h), not late wake-ups.
    std::uint64_t lost = 0;
    double dt_s = 0;
    if (ticked_) {
        const double gap = now - last_tick_s_.load(std::memory_order_relaxed);
        if (gap > max_tick_gap_s_.load(std::memory_order_relaxed))
            max_tick_gap_s_.store(gap, std::memory_order_relaxed);
        const double periods = std::floor(gap / options_.period_s + 0.5);
        if (periods > 1) lost = static_cast<std::uint64_t>(std::min(periods - 1, 1e15));
        dt_s = std::clamp(gap, 0.0, options_.max_tick_gap_s);
    }
    if (!ticked_ || now > last_tick_s_.load(std::memory_order_relaxed))
        last_tick_s_.store(now, std::memory_order_relaxed);
    ticked_ = true;

    if (in.stage_measured != 0) {
        const Eigen::Vector3d m = Eigen::Map<const Eigen::Vector3d>(in.stage_measured_um);
        const double at = now - in.stage_measured_age_s;
        if (m.allFinite() && std::isfinite(at) && in.stage_measured_age_s >= 0) history_.measured(at, m);
    }

    otf_teleop_input tin{};
    tin.struct_size = sizeof tin;
    tin.time_s = now;
    std::copy(in.stylus_mm, in.stylus_mm + 3, tin.stylus_mm);
    std::copy(in.stylus_velocity_mm_s, in.stylus_velocity_mm_s + 3, tin.stylus_velocity_mm_s);
    tin.haptic_age_s = in.haptic_age_s;
    tin.stage_age_s = in.stage_age_s;
    const double exposure = newest_exposure_s_.load(std::memory_order_relaxed);
    tin.camera_age_s = std::isnan(exposure) ? HUGE_VAL : now - exposure;
    const std::int32_t statuses[3] = {in.haptic_status, in.stage_status, in.camera_status};
    for (int k = 0; k < 3; ++k)
        if (statuses[k] != OTF_OK) tin.faults |= device_bits[k];
    const std::uint32_t faults = teleop_.faults_of(tin);

    // A device that reports a fault has failed: the trial's outcome, unless it has one.
    for (int k = 0; k < 3 && outcome_.load(std::memory_order_relaxed) == OTF_OUTCOME_RUNNING; ++k)
        if (statuses[k] != OTF_OK) {
            failed_device_.store(static_cast<std::int32_t>(device_bits[k]));
            failed_status_.store(statuses[k]);
            outcome_time_s_[OTF_OUTCOME_DEVICE_FAILURE].store(now);
            conclude(OTF_OUTCOME_DEVICE_FAILURE, now);
        }

    // Engage only on an explicit request (session.h, "Policy").
    const std::int32_t pressed = in.buttons & ~previous_buttons_ & options_.engage_buttons;
    previous_buttons_ = in.buttons;
    const bool engage = engage_requested_.exchange(false, std::memory_order_acq_rel) || pressed != 0;
    if (disengage_requested_.exchange(false, std::memory_order_acq_rel) && teleop_.engaged()) {
        teleop_.disengage();
        event(OTF_EVENT_DISENGAGED, now);
    }
    const std::int32_t outcome = outcome_.load(std::memory_order_acquire);
    const bool over = outcome != OTF_OUTCOME_RUNNING;
    const bool has_task = has_task_.load(std::memory_order_acquire);
    const Eigen::Vector3d stylus = Eigen::Map<const Eigen::Vector3d>(in.stylus_mm);
    if (engage && !over && has_task && faults == 0 && stylus.allFinite()) {
        teleop_.engage(stylus, now);
        event(OTF_EVENT_ENGAGED, now);
        if (std::isnan(first_engage_s_.load(std::memory_order_relaxed)))
            first_engage_s_.store(now, std::memory_order_relaxed);
    }
    if (over && teleop_.engaged()) teleop_.disengage();

    // The trap channel (session.h, "Measured trap force").
    take_offsets(now, in);
    const std::int32_t mode = feedback_mode_.load(std::memory_order_relaxed);
    const feedback::Channel channel =
        feedback_.evaluate(now, feedback_gain_N_per_pN_.load(std::memory_order_relaxed));
    const bool trap_on = mode != OTF_FEEDBACK_GUIDANCE;

    // The trapped sphere stays at least its radius above the glass (teleop.hpp).
    const SceneSnapshot& scene = teleop_.guidance().snapshot();
    teleop_.set_floor_um(scene.has_trapped ? scene.trapped_radius_um : -HUGE_VAL);
    otf_teleop_output tout{};
    tout.struct_size = sizeof tout;
    teleop_.tick(&tout, tin, trap_on ? channel.force_N() : Eigen::Vector3d::Zero(),
                 mode != OTF_FEEDBACK_TRAP);
    const bool displayed = (tout.flags & OTF_TELEOP_ENGAGED) && !(tout.flags & OTF_TELEOP_FAULTED);
    bool passivity = false;
    if (trap_on && displayed) passivity = control_passivity(&tout, in, dt_s, channel);

    // Faults and their clearing, per device.
    for (int k = 0; k < 4; ++k) {
        const std::uint32_t bit = device_bits[k];
        if ((faults & bit) && !(fault_bits_ & bit))
            event(OTF_EVENT_FAULT, now, static_cast<std::int32_t>(bit),
                  k < 3 && statuses[k] != OTF_OK ? statuses[k] : OTF_E_TIMEOUT);
        if (!(faults & bit) && (fault_bits_ & bit))
            event(OTF_EVENT_CLEARED, now, static_cast<std::int32_t>(bit));
    }
    fault_bits_ = faults;

    if (!over && has_task) check_binding(now, dt_s, tout);
    const Eigen::Vector3d target = Eigen::Map<const Eigen::Vector3d>(tout.stage_target_um);
    history_.commanded(now, target);

    *out = otf_session_output{};
    out->struct_size = sizeof *out;
    out->flags = tout.flags;
    std::copy(tout.force_N, tout.force_N + 3, out->force_N);
    std::copy(tout.stage_target_um, tout.stage_target_um + 3, out->stage_target_um);
    std::copy(tout.trapped_um, tout.trapped_um + 3, out->trapped_um);
    std::copy(tout.field_N, tout.field_N + 3, out->field_N);
    std::copy(tout.fixture_N, tout.fixture_N + 3, out->fixture_N);
    std::copy(tout.drag_N, tout.drag_N + 3, out->drag_N);
    out->lost_periods = lost;
    Eigen::Map<Eigen::Vector3d>(out->trap_force_pN) = channel.trap_force_pN;
    if (trap_on && channel.stale) out->flags |= OTF_SESSION_TRAP_STALE;
    if (trap_on && displayed) {
        Eigen::Map<Eigen::Vector3d>(out->feedback_N) = channel.force_N();
        if (channel.warning) out->flags |= OTF_SESSION_ESCAPE_WARNING;
        if (passivity) out->flags |= OTF_SESSION_PASSIVITY;
    }
    const std::int32_t now_outcome = outcome_.load(std::memory_order_acquire);
    if (lost > 0) out->flags |= OTF_SESSION_LATE;
    if (now_outcome == OTF_OUTCOME_ESCAPED) out->flags |= OTF_SESSION_ESCAPED;
    if (now_outcome == OTF_OUTCOME_BOUND) out->flags |= OTF_SESSION_BOUND;
    if (now_outcome != OTF_OUTCOME_RUNNING) out->flags |= OTF_SESSION_FINISHED;
    if (!has_task) out->flags |= OTF_SESSION_NO_TASK;
    count(tout, lost, Eigen::Map<const Eigen::Vector3d>(tout.force_N));
}

// The passivity observer and controller on what is sent (physics.md section 11): the
// trap channel is the force sent less the guidance and the open-loop cue, so the step
// limit and the saturation that shaped it are inside what the observer sees.
bool Session::control_passivity(otf_teleop_output* tout, const otf_session_input& in, double dt_s,
                                const feedback::Channel& channel) {
    const Eigen::Vector3d velocity = Eigen::Map<const Eigen::Vector3d>(in.stylus_velocity_mm_s);
    const Eigen::Vector3d sent = Eigen::Map<const Eigen::Vector3d>(tout->force_N);
    const Eigen::Vector3d unobserved = teleop_.guidance_N() + channel.cue_N;
    feedback::PassivityController& pc = feedback_.passivity();
    const Eigen::Vector3d force = pc.controlled(sent, unobserved, last_force_N_,
                                                teleop_.max_force_step_N(), velocity, dt_s);
    const bool cut = force != sent;
    if (cut) {
        Eigen::Map<Eigen::Vector3d>(tout->force_N) = force;
        teleop_.replace_force(force);
        passivity_ticks_.fetch_add(1, std::memory_order_relaxed);
    }
    pc.commit(force - unobserved, velocity, dt_s);
    if (channel.cue_started) escape_warnings_.fetch_add(1, std::memory_order_relaxed);
    passivity_energy_mJ_.store(pc.energy_mJ(), std::memory_order_relaxed);
    passivity_min_energy_mJ_.store(pc.min_energy_mJ(), std::memory_order_relaxed);
    return cut;
}

void Session::check_binding(double time_s, double dt_s, const otf_teleop_output& out) {
    if (!(out.flags & OTF_TELEOP_ENGAGED) || (out.flags & OTF_TELEOP_FAULTED)) {
        contact_s_ = 0;
        return;
    }
    const SceneSnapshot& scene = teleop_.guidance().snapshot();
    if (!scene.has_binding_line || !scene.has_trapped) return;
    // Contact as otforce/metrics.h counts it: within 1 % of the sum of the radii.
    const double reach = 1.01 * (scene.binding_line.anchor_radius_um + scene.trapped_radius_um);
    const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(out.trapped_um);
    contact_s_ = (p - scene.binding_line.anchor_um).norm() <= reach ? contact_s_ + dt_s : 0.0;
    if (contact_s_ < options_.bind_contact_s) return;
    outcome_time_s_[OTF_OUTCOME_BOUND].store(time_s);
    if (conclude(OTF_OUTCOME_BOUND, time_s))
        event(OTF_EVENT_BOUND, time_s, 0, 0, trapped_id_.load(std::memory_order_relaxed));
}

void Session::count(const otf_teleop_output& out, std::uint64_t lost, const Eigen::Vector3d& force) {
    ticks_.fetch_add(1, std::memory_order_relaxed);
    lost_periods_.fetch_add(lost, std::memory_order_relaxed);
    if (lost > 0) late_ticks_.fetch_add(1, std::memory_order_relaxed);
    if (out.flags & OTF_TELEOP_STEP_LIMITED) step_limited_ticks_.fetch_add(1, std::memory_order_relaxed);
    const double step = (force - last_force_N_).norm();
    if (step > max_force_step_N_.load(std::memory_order_relaxed))
        max_force_step_N_.store(step, std::memory_order_relaxed);
    last_force_N_ = force;
    // The trial: from the first engage until the outcome.
    if (std::isnan(first_engage_s_.load(std::memory_order_relaxed)) ||
        outcome_.load(std::memory_order_relaxed) != OTF_OUTCOME_RUNNING)
        return;
    trial_ticks_.fetch_add(1, std::memory_order_relaxed);
    if (out.flags & OTF_TELEOP_FAULTED) faulted_ticks_.fetch_add(1, std::memory_order_relaxed);
}

void Session::fail_safe(otf_session_output* out, std::int32_t status) {
    otf_teleop_output tout{};
    teleop_.fail_safe(&tout);
    *out = otf_session_output{};
    out->struct_size = sizeof *out;
    out->flags = tout.flags;
    std::copy(tout.stage_target_um, tout.stage_target_um + 3, out->stage_target_um);
    std::copy(tout.trapped_um, tout.trapped_um + 3, out->trapped_um);
    const double at = last_tick_s_.load(std::memory_order_relaxed);
    event(OTF_EVENT_FAULT, at, 0, status);
    count(tout, 0, Eigen::Vector3d::Zero());
}

}  // namespace otf::session
