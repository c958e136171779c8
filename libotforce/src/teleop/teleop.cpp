#include "teleop/teleop.hpp"

#include <algorithm>
#include <limits>

#include "core/error.hpp"

namespace otf {

otf_teleop_options Teleop::defaults() {
    otf_teleop_options o{};
    o.struct_size = sizeof o;
    // No default beam: (0, 0, 0) would put the sphere below the glass (teleop.h).
    std::fill(o.beam_camera_um, o.beam_camera_um + 3, std::numeric_limits<double>::quiet_NaN());
    // A 1 kHz device misses five ticks; the stage answers at its round trip (hundreds of
    // ms over the NV 40/3 link, physics.md section 10); a camera at 2 frames per second.
    o.haptic_stale_s = 0.005;
    o.stage_stale_s = 0.25;
    o.camera_stale_s = 0.5;
    // physics.md section 10: a late tick must never produce a force spike. 0.05 N per tick
    // takes the force from 0 to the 2 N cap in 40 ms, slower than any contact the field
    // renders but far below what a hand notices as a jolt.
    o.max_force_step_N = 0.05;
    o.max_tick_gap_s = 0.05;
    return o;
}

const std::array<FieldSpan, 7>& Teleop::fields() {
    static const std::array<FieldSpan, 7> table = {
        OTF_FIELD(otf_teleop_options, struct_size),   OTF_FIELD(otf_teleop_options, beam_camera_um),
        OTF_FIELD(otf_teleop_options, haptic_stale_s), OTF_FIELD(otf_teleop_options, stage_stale_s),
        OTF_FIELD(otf_teleop_options, camera_stale_s), OTF_FIELD(otf_teleop_options, max_force_step_N),
        OTF_FIELD(otf_teleop_options, max_tick_gap_s),
    };
    return table;
}

const std::array<FieldSpan, 8>& Teleop::input_fields() {
    static const std::array<FieldSpan, 8> table = {
        OTF_FIELD(otf_teleop_input, struct_size),  OTF_FIELD(otf_teleop_input, faults),
        OTF_FIELD(otf_teleop_input, time_s),       OTF_FIELD(otf_teleop_input, stylus_mm),
        OTF_FIELD(otf_teleop_input, stylus_velocity_mm_s), OTF_FIELD(otf_teleop_input, haptic_age_s),
        OTF_FIELD(otf_teleop_input, stage_age_s),  OTF_FIELD(otf_teleop_input, camera_age_s),
    };
    return table;
}

const std::array<FieldSpan, 8>& Teleop::output_fields() {
    static const std::array<FieldSpan, 8> table = {
        OTF_FIELD(otf_teleop_output, struct_size),  OTF_FIELD(otf_teleop_output, flags),
        OTF_FIELD(otf_teleop_output, force_N),      OTF_FIELD(otf_teleop_output, stage_target_um),
        OTF_FIELD(otf_teleop_output, trapped_um),   OTF_FIELD(otf_teleop_output, field_N),
        OTF_FIELD(otf_teleop_output, fixture_N),    OTF_FIELD(otf_teleop_output, drag_N),
    };
    return table;
}

Teleop::Teleop(std::shared_ptr<Guidance> guidance, std::shared_ptr<Governor> governor,
               double um_per_mm, const otf_teleop_options& options)
    : guidance_(std::move(guidance)),
      governor_(std::move(governor)),
      um_per_mm_(um_per_mm),
      options_(options),
      beam_um_(Eigen::Map<const Eigen::Vector3d>(options.beam_camera_um)) {
    if (beam_um_.hasNaN())
        throw Error(OTF_E_INVALID_ARG,
                    "beam_camera_um is not set: give where the beam sits in the camera frame "
                    "(um); no default is safe, since a wrong one puts the trapped sphere "
                    "below the glass");
    if (!beam_um_.allFinite()) throw Error(OTF_E_INVALID_ARG, "beam_camera_um holds an Inf");
    require_positive("haptic_stale_s", options.haptic_stale_s);
    require_positive("stage_stale_s", options.stage_stale_s);
    require_positive("camera_stale_s", options.camera_stale_s);
    require_positive("max_force_step_N", options.max_force_step_N);
    require_positive("max_tick_gap_s", options.max_tick_gap_s);
}

void Teleop::engage(const Eigen::Vector3d& stylus_mm, double time_s) {
    require_finite("time_s", time_s);
    if (!stylus_mm.allFinite()) throw Error(OTF_E_INVALID_ARG, "stylus_mm holds a NaN or Inf");
    // Re-index: the sphere stays where it is, and the stylus continues from here.
    stylus_origin_mm_ = stylus_mm;
    sphere_origin_um_ = beam_um_ - governor_->position_um();
    guidance_->engage(time_s);
    last_time_s_ = time_s;
    engaged_ = true;
    faulted_ = false;
}

void Teleop::disengage() {
    engaged_ = false;
    last_force_N_.setZero();
}

std::uint32_t Teleop::faults_of(const otf_teleop_input& in) const {
    std::uint32_t faults = in.faults;
    // A NaN age fails every comparison: it counts as stale too.
    if (!(in.haptic_age_s <= options_.haptic_stale_s)) faults |= OTF_TELEOP_FAULT_HAPTIC;
    if (!(in.stage_age_s <= options_.stage_stale_s)) faults |= OTF_TELEOP_FAULT_STAGE;
    if (!(in.camera_age_s <= options_.camera_stale_s)) faults |= OTF_TELEOP_FAULT_CAMERA;
    if (ticked_ && in.time_s - last_tick_s_ > options_.max_tick_gap_s) faults |= OTF_TELEOP_FAULT_LOOP;
    return faults;
}

void Teleop::hold(otf_teleop_output* out, std::uint32_t flags) {
    *out = otf_teleop_output{};
    out->flags = flags;
    last_force_N_.setZero();
    const Eigen::Vector3d stage = governor_->position_um();
    Eigen::Map<Eigen::Vector3d>(out->stage_target_um) = stage;
    Eigen::Map<Eigen::Vector3d>(out->trapped_um) = beam_um_ - stage;
}

void Teleop::fail_safe(otf_teleop_output* out) {
    faulted_ = true;
    hold(out, engaged_ ? OTF_TELEOP_FAULTED | OTF_TELEOP_ENGAGED : OTF_TELEOP_FAULTED);
}

void Teleop::tick(otf_teleop_output* out, const otf_teleop_input& in,
                  const Eigen::Vector3d& extra_N, bool guidance_on) {
    const Eigen::Vector3d stylus = Eigen::Map<const Eigen::Vector3d>(in.stylus_mm);
    const Eigen::Vector3d velocity = Eigen::Map<const Eigen::Vector3d>(in.stylus_velocity_mm_s);
    require_finite("time_s", in.time_s);
    const std::uint32_t faults = faults_of(in);
    ticked_ = true;
    last_tick_s_ = std::max(last_tick_s_, in.time_s);
    if (faults != 0) faulted_ = true;
    if (faulted_) return fail_safe(out);
    if (!engaged_) return hold(out, 0);  // the clutch: held, not faulted
    if (!stylus.allFinite() || !velocity.allFinite())
        throw Error(OTF_E_INVALID_ARG, "the stylus reading holds a NaN or Inf");
    // physics.md section 2: 1 mm of stylus moves the sphere um_per_mm (0.6 um) on the coverslip.
    Eigen::Vector3d wanted_um = sphere_origin_um_ + (stylus - stylus_origin_mm_) * um_per_mm_;
    // A sphere's centre cannot go below its radius above the glass (physics.md section 2):
    // wanting it there would pull the trap down through a bead the glass holds back.
    const bool floored = wanted_um.z() < floor_um_;
    if (floored) wanted_um.z() = floor_um_;
    const Eigen::Vector3d limit = Eigen::Vector3d::Constant(1e6);
    const double dt_s = std::max(0.0, in.time_s - last_time_s_);
    last_time_s_ = std::max(last_time_s_, in.time_s);
    const std::uint32_t governor_flags =
        governor_->step((beam_um_ - wanted_um).cwiseMax(-limit).cwiseMin(limit), dt_s);
    otf_guidance_forces forces{};
    forces.struct_size = sizeof forces;
    guidance_->evaluate(&forces, beam_um_ - governor_->position_um(), velocity, in.time_s);
    const Eigen::Vector3d previous = last_force_N_;
    hold(out, OTF_TELEOP_ENGAGED);  // the stage and sphere where the governor put them
    Eigen::Vector3d force = Eigen::Map<const Eigen::Vector3d>(forces.total_N);
    bool saturated = (forces.flags & OTF_GUIDANCE_SATURATED) != 0;
    guidance_N_ = force;
    if (!guidance_on || !extra_N.isZero(0.0)) {
        if (!extra_N.allFinite()) throw Error(OTF_E_INTERNAL, "the trap force is not finite");
        if (!guidance_on) force.setZero();
        guidance_N_ = force;
        force += extra_N;
        // The same cap as the guidance's, on the magnitude (guidance.h).
        const double cap = guidance_->options().force_max_N;
        const double magnitude = force.norm();
        saturated = magnitude > cap;
        if (saturated) force *= cap / magnitude;
    }
    if (saturated) out->flags |= OTF_TELEOP_SATURATED;
    if (governor_flags & OTF_GOVERNOR_SPEED_LIMITED) out->flags |= OTF_TELEOP_SPEED_LIMITED;
    if ((governor_flags & OTF_GOVERNOR_TRAVEL_CLAMPED) || floored) out->flags |= OTF_TELEOP_TRAVEL_CLAMPED;
    // The step limit (teleop.h): towards the guidance force by at most max_force_step_N.
    const double step = (force - previous).norm();
    if (step > options_.max_force_step_N) {
        force = previous + (force - previous) * (options_.max_force_step_N / step);
        out->flags |= OTF_TELEOP_STEP_LIMITED;
    }
    last_force_N_ = force;
    Eigen::Map<Eigen::Vector3d>(out->force_N) = force;
    std::copy(forces.field_N, forces.field_N + 3, out->field_N);
    std::copy(forces.fixture_N, forces.fixture_N + 3, out->fixture_N);
    std::copy(forces.drag_N, forces.drag_N + 3, out->drag_N);
}

}  // namespace otf
