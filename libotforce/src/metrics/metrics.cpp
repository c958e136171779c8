#include "metrics/metrics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace otf {

namespace {

using constants::degrees_per_radian;

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const double na = a.norm(), nb = b.norm();
    if (!(na > 0 && nb > 0)) return 0.0;
    // atan2 of |a x b| and a.b keeps small angles accurate, where acos loses them.
    return std::atan2(a.cross(b).norm(), a.dot(b)) * degrees_per_radian;
}

}  // namespace

const std::array<FieldSpan, 10>& trial_metrics_fields() {
    static const std::array<FieldSpan, 10> table = {
        OTF_FIELD(otf_trial_metrics, struct_size),
        OTF_FIELD(otf_trial_metrics, bound),
        OTF_FIELD(otf_trial_metrics, completion_time_s),
        OTF_FIELD(otf_trial_metrics, steering_contact_s),
        OTF_FIELD(otf_trial_metrics, steering_max_penetration_um),
        OTF_FIELD(otf_trial_metrics, binding_contact_s),
        OTF_FIELD(otf_trial_metrics, binding_max_penetration_um),
        OTF_FIELD(otf_trial_metrics, binding_max_angle_deg),
        OTF_FIELD(otf_trial_metrics, final_angle_deg),
        OTF_FIELD(otf_trial_metrics, final_elevation_um),
    };
    return table;
}

otf_trial_metrics trial_metrics(const SceneSnapshot& scene, const double* t_s,
                                const double* trapped_xyz_um, std::size_t count) {
    if (!scene.has_trapped) throw Error(OTF_E_INVALID_ARG, "the committed scene has no trapped sphere");
    if (!scene.has_binding_line)
        throw Error(OTF_E_INVALID_ARG, "the committed scene has no selected binding site");
    if (count == 0) throw Error(OTF_E_INVALID_ARG, "a trial needs at least one sample");
    for (std::size_t k = 0; k < count; ++k) {
        if (!std::isfinite(t_s[k]))
            throw Error(OTF_E_INVALID_ARG, "t_s[" + std::to_string(k) + "] is not finite");
        if (k > 0 && !(t_s[k] > t_s[k - 1]))
            throw Error(OTF_E_INVALID_ARG, "t_s must increase; sample " + std::to_string(k) +
                                               " is not later than the one before");
        require_point("trapped_xyz_um", k, trapped_xyz_um + 3 * k);
    }
    const BindingLine& line = scene.binding_line;
    const double r_t = scene.trapped_radius_um;
    const Eigen::Vector3d to_goal = scene.goal_um - line.anchor_um;
    otf_trial_metrics m{};
    m.completion_time_s = t_s[count - 1] - t_s[0];
    for (std::size_t k = 0; k < count; ++k) {
        const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(trapped_xyz_um + 3 * k);
        const double dt = k + 1 < count ? t_s[k + 1] - t_s[k] : 0.0;
        bool touches_obstacle = false;
        scene.grid.visit(p, r_t + scene.max_obstacle_radius_um, [&](std::uint32_t i) {
            const Obstacle& o = scene.obstacles[i];
            Proximity near;
            if (!proximity(o, p, r_t + o.radius_um, &near)) return;
            const double depth = r_t + o.radius_um - near.core_distance_um;
            if (o.id == line.anchor_id) {
                m.binding_max_penetration_um = std::max(m.binding_max_penetration_um, depth);
                m.binding_contact_s += dt;
                m.binding_max_angle_deg =
                    std::max(m.binding_max_angle_deg, angle_deg(to_goal, p - line.anchor_um));
            } else {
                m.steering_max_penetration_um = std::max(m.steering_max_penetration_um, depth);
                touches_obstacle = true;
            }
        });
        if (touches_obstacle) m.steering_contact_s += dt;
    }
    const Eigen::Vector3d last = Eigen::Map<const Eigen::Vector3d>(trapped_xyz_um + 3 * (count - 1));
    const Eigen::Vector3d offset = last - line.anchor_um;
    m.final_angle_deg = angle_deg(Eigen::Vector3d(line.direction.x(), line.direction.y(), 0),
                                  Eigen::Vector3d(offset.x(), offset.y(), 0));
    m.final_elevation_um = offset.z();
    m.bound = offset.norm() <= 1.01 * (line.anchor_radius_um + r_t) ? 1 : 0;
    return m;
}

}  // namespace otf
