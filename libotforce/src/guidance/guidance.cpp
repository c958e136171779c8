#include "guidance/guidance.hpp"

#include <algorithm>
#include <cmath>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "guidance/kernels.hpp"

namespace otf {

otf_guidance_options Guidance::defaults() {
    otf_guidance_options o{};
    o.struct_size = sizeof o;
    o.goal_kernel = OTF_GOAL_PARABOLIC;      // physics.md section 3
    o.obstacle_kernel = OTF_OBSTACLE_CUBIC;  // physics.md section 3
    o.alpha_N_per_mm = 0.007;                // paper section 8.1
    o.beta_mm2_per_N = 1200.0;               // paper section 8.1
    o.influence_factor = 1.2;                // paper section 6a
    o.firas_eta_N_mm3 = 0.009;
    o.fixture_stiffness_N_per_mm = 0.2;      // paper section 6c
    o.fixture_activation_factor = 1.2;       // paper section 6c
    o.damping_N_s_per_mm = constants::paper_damping_N_s_per_mm;  // paper section 6b
    o.device_max_damping_N_s_per_mm = constants::omni_max_damping_N_s_per_mm;  // physics.md section 4
    o.force_max_N = constants::force_max_N;  // paper section 6
    o.ramp_in_s = 0.5;
    return o;
}

const std::array<FieldSpan, 13>& Guidance::fields() {
    static const std::array<FieldSpan, 13> table = {
        OTF_FIELD(otf_guidance_options, struct_size),
        OTF_FIELD(otf_guidance_options, goal_kernel),
        OTF_FIELD(otf_guidance_options, obstacle_kernel),
        OTF_FIELD(otf_guidance_options, alpha_N_per_mm),
        OTF_FIELD(otf_guidance_options, beta_mm2_per_N),
        OTF_FIELD(otf_guidance_options, influence_factor),
        OTF_FIELD(otf_guidance_options, firas_eta_N_mm3),
        OTF_FIELD(otf_guidance_options, fixture_stiffness_N_per_mm),
        OTF_FIELD(otf_guidance_options, fixture_activation_factor),
        OTF_FIELD(otf_guidance_options, damping_N_s_per_mm),
        OTF_FIELD(otf_guidance_options, device_max_damping_N_s_per_mm),
        OTF_FIELD(otf_guidance_options, force_max_N),
        OTF_FIELD(otf_guidance_options, ramp_in_s),
    };
    return table;
}

const std::array<FieldSpan, 9>& Guidance::force_fields() {
    static const std::array<FieldSpan, 9> table = {
        OTF_FIELD(otf_guidance_forces, struct_size),
        OTF_FIELD(otf_guidance_forces, flags),
        OTF_FIELD(otf_guidance_forces, total_N),
        OTF_FIELD(otf_guidance_forces, field_N),
        OTF_FIELD(otf_guidance_forces, fixture_N),
        OTF_FIELD(otf_guidance_forces, drag_N),
        OTF_FIELD(otf_guidance_forces, potential_N_mm),
        OTF_FIELD(otf_guidance_forces, ramp),
        OTF_FIELD(otf_guidance_forces, unsaturated_N),
    };
    return table;
}

Guidance::Guidance(std::shared_ptr<Scene::Store> store, double mm_per_um,
                   const otf_guidance_options& options)
    : reader_(std::move(store)), mm_per_um_(mm_per_um), options_(options) {
    if (options.goal_kernel != OTF_GOAL_PARABOLIC && options.goal_kernel != OTF_GOAL_CONICAL)
        throw Error(OTF_E_INVALID_ARG, "goal_kernel is " + std::to_string(options.goal_kernel) +
                                           "; it must be an otf_goal_kernel");
    if (options.obstacle_kernel != OTF_OBSTACLE_CUBIC && options.obstacle_kernel != OTF_OBSTACLE_FIRAS)
        throw Error(OTF_E_INVALID_ARG, "obstacle_kernel is " +
                                           std::to_string(options.obstacle_kernel) +
                                           "; it must be an otf_obstacle_kernel");
    require_non_negative("alpha_N_per_mm", options.alpha_N_per_mm);
    require_positive("beta_mm2_per_N", options.beta_mm2_per_N);
    require_non_negative("firas_eta_N_mm3", options.firas_eta_N_mm3);
    require_non_negative("fixture_stiffness_N_per_mm", options.fixture_stiffness_N_per_mm);
    require_non_negative("damping_N_s_per_mm", options.damping_N_s_per_mm);
    require_non_negative("device_max_damping_N_s_per_mm", options.device_max_damping_N_s_per_mm);
    require_positive("force_max_N", options.force_max_N);
    require_non_negative("ramp_in_s", options.ramp_in_s);
    if (!(require_finite("influence_factor", options.influence_factor) >= 1.0))
        throw Error(OTF_E_DOMAIN, "influence_factor must be at least 1: the field must reach contact");
    if (!(require_finite("fixture_activation_factor", options.fixture_activation_factor) >= 1.0))
        throw Error(OTF_E_DOMAIN, "fixture_activation_factor must be at least 1");
    damping_N_s_per_mm_ = std::min(options.damping_N_s_per_mm, options.device_max_damping_N_s_per_mm);
}

void Guidance::engage(double time_s) {
    engaged_at_s_ = require_finite("time_s", time_s);
    engaged_ = true;
}

double Guidance::ramp_at(double time_s) const {
    if (!engaged_) return 0.0;
    if (!(options_.ramp_in_s > 0)) return 1.0;
    // No step in force or its rate.
    return kernels::smoothstep((time_s - engaged_at_s_) / options_.ramp_in_s);
}

FieldSample Guidance::field_of(const SceneSnapshot& scene, const Eigen::Vector3d& p_um) const {
    if (!scene.has_trapped)
        throw Error(OTF_E_INVALID_ARG, "the committed scene has no trapped sphere");
    FieldSample sample;
    if (scene.has_goal) {
        // physics.md section 2: the field is evaluated on distances in haptic mm.
        const Eigen::Vector3d to_goal_mm = (scene.goal_um - p_um) * mm_per_um_;
        const double d_mm = to_goal_mm.norm();
        const kernels::Radial goal = options_.goal_kernel == OTF_GOAL_CONICAL
                                         ? kernels::goal_conical(d_mm, options_.alpha_N_per_mm)
                                         : kernels::goal_parabolic(d_mm, options_.alpha_N_per_mm);
        sample.potential_N_mm += goal.potential_N_mm;
        if (d_mm > 0) sample.force_N += goal.force_N * to_goal_mm / d_mm;
    }
    const double factor = options_.influence_factor;
    const double r_t = scene.trapped_radius_um;
    scene.grid.visit(p_um, factor * (r_t + scene.max_obstacle_radius_um), [&](std::uint32_t i) {
        const Obstacle& o = scene.obstacles[i];
        const double contact_um = r_t + o.radius_um;
        Proximity near;
        if (!proximity(o, p_um, factor * contact_um, &near)) return;
        // Inside a box (g < 0) the field holds at its contact value, pointing out through
        // the nearest face.
        const double g_mm = std::max(0.0, near.core_distance_um) * mm_per_um_;
        const double r_mm = factor * contact_um * mm_per_um_;
        const kernels::Radial push =
            options_.obstacle_kernel == OTF_OBSTACLE_FIRAS
                ? kernels::obstacle_firas(g_mm, contact_um * mm_per_um_, r_mm, options_.firas_eta_N_mm3)
                : kernels::obstacle_cubic(g_mm, r_mm, options_.beta_mm2_per_N);
        sample.potential_N_mm += push.potential_N_mm;
        sample.force_N += push.force_N * near.away;
        sample.contact = sample.contact || near.core_distance_um <= contact_um;
    });
    return sample;
}

Eigen::Vector3d Guidance::fixture_of(const SceneSnapshot& scene, const Eigen::Vector3d& p_um,
                                     bool* active) const {
    *active = false;
    if (!scene.has_binding_line) return Eigen::Vector3d::Zero();
    const BindingLine& line = scene.binding_line;
    const Eigen::Vector3d from_anchor = p_um - line.anchor_um;
    const double activation_um =
        options_.fixture_activation_factor * (line.anchor_radius_um + scene.trapped_radius_um);
    const double distance_um = from_anchor.norm();
    if (!(distance_um < activation_um)) return Eigen::Vector3d::Zero();
    // Fade in over the outer 10 % of the activation radius (see guidance.h).
    const double strength = kernels::smoothstep((activation_um - distance_um) / (0.1 * activation_um));
    *active = true;
    // physics.md section 5: F = -k d_perp, d_perp the offset from the line, in mm.
    const Eigen::Vector3d off_line_um = from_anchor - from_anchor.dot(line.direction) * line.direction;
    return -options_.fixture_stiffness_N_per_mm * strength * (off_line_um * mm_per_um_);
}

void Guidance::evaluate(otf_guidance_forces* out, const Eigen::Vector3d& p_um,
                        const Eigen::Vector3d& stylus_velocity_mm_s, double time_s) {
    require_finite("time_s", time_s);
    if (!stylus_velocity_mm_s.allFinite())
        throw Error(OTF_E_INVALID_ARG, "stylus_velocity_mm_s holds a NaN or Inf");
    const SceneSnapshot& scene = *reader_.acquire();
    const FieldSample field = field_of(scene, p_um);
    bool fixture_active = false;
    const Eigen::Vector3d fixture = fixture_of(scene, p_um, &fixture_active);
    const Eigen::Vector3d drag = -damping_N_s_per_mm_ * stylus_velocity_mm_s;  // paper section 6b
    const double ramp = ramp_at(time_s);
    Eigen::Vector3d total = ramp * (field.force_N + fixture + drag);
    const double magnitude = total.norm();
    std::uint32_t flags = 0;
    // Saturate the magnitude, not each axis, so the direction the operator feels is kept.
    if (!std::isfinite(magnitude)) {
        throw Error(OTF_E_INTERNAL, "the force is not finite");
    } else if (magnitude > options_.force_max_N) {
        total *= options_.force_max_N / magnitude;
        flags |= OTF_GUIDANCE_SATURATED;
    }
    if (fixture_active) flags |= OTF_GUIDANCE_FIXTURE_ACTIVE;
    if (field.contact) flags |= OTF_GUIDANCE_CONTACT;
    out->flags = flags;
    Eigen::Map<Eigen::Vector3d>(out->total_N) = total;
    Eigen::Map<Eigen::Vector3d>(out->field_N) = field.force_N;
    Eigen::Map<Eigen::Vector3d>(out->fixture_N) = fixture;
    Eigen::Map<Eigen::Vector3d>(out->drag_N) = drag;
    out->potential_N_mm = field.potential_N_mm;
    out->ramp = ramp;
    out->unsaturated_N = magnitude;
}

}  // namespace otf
