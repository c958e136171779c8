#include "scene/obstacle.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace otf {

Eigen::Vector3d Obstacle::centre_um() const {
    return shape == OTF_SHAPE_CAPSULE ? Eigen::Vector3d(0.5 * (a_um + b_um)) : a_um;
}

void Obstacle::core_bounds(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const {
    switch (shape) {
        case OTF_SHAPE_CAPSULE:
            *lo = a_um.cwiseMin(b_um);
            *hi = a_um.cwiseMax(b_um);
            return;
        case OTF_SHAPE_BOX:
            *lo = a_um - b_um;
            *hi = a_um + b_um;
            return;
        case OTF_SHAPE_SPHERE:
            break;
    }
    *lo = *hi = a_um;
}

void Obstacle::move_to(const Eigen::Vector3d& centre_um) {
    const Eigen::Vector3d shift = centre_um - this->centre_um();
    a_um += shift;
    if (shape == OTF_SHAPE_CAPSULE) b_um += shift;
}

namespace {

// Any unit vector perpendicular to `axis` (a unit vector).
Eigen::Vector3d perpendicular(const Eigen::Vector3d& axis) {
    const Eigen::Vector3d other = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX()
                                                           : Eigen::Vector3d::UnitY();
    return axis.cross(other).normalized();
}

// The nearest point of segment a..b to p.
Eigen::Vector3d nearest_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& p) {
    const Eigen::Vector3d ab = b - a;
    const double length2 = ab.squaredNorm();
    const double t = length2 > 0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
    return a + t * ab;
}

}  // namespace

bool proximity(const Obstacle& obstacle, const Eigen::Vector3d& p, double reach_um,
               Proximity* out) {
    if (obstacle.shape == OTF_SHAPE_BOX) {
        const Eigen::Vector3d lo = obstacle.a_um - obstacle.b_um, hi = obstacle.a_um + obstacle.b_um;
        const Eigen::Vector3d nearest = p.cwiseMax(lo).cwiseMin(hi);
        const Eigen::Vector3d offset = p - nearest;
        const double outside = offset.norm();
        if (outside > 0) {
            if (!(outside < reach_um)) return false;
            out->core_distance_um = outside;
            out->away = offset / outside;
            return true;
        }
        // Inside: the way out is through the nearest face.
        const Eigen::Vector3d to_lo = p - lo, to_hi = hi - p;
        Eigen::Index axis_lo, axis_hi;
        const double d_lo = to_lo.minCoeff(&axis_lo), d_hi = to_hi.minCoeff(&axis_hi);
        out->away = Eigen::Vector3d::Zero();
        if (d_lo < d_hi) {
            out->core_distance_um = -d_lo;
            out->away[axis_lo] = -1.0;
        } else {
            out->core_distance_um = -d_hi;
            out->away[axis_hi] = 1.0;
        }
        return true;
    }
    const Eigen::Vector3d core = obstacle.shape == OTF_SHAPE_CAPSULE
                                     ? nearest_on_segment(obstacle.a_um, obstacle.b_um, p)
                                     : obstacle.a_um;
    const Eigen::Vector3d offset = p - core;
    const double g = offset.norm();
    if (!(g < reach_um)) return false;
    out->core_distance_um = g;
    if (g > 0) {
        out->away = offset / g;
    } else {
        // On the core itself any direction off it is as good; keep the force finite.
        const Eigen::Vector3d axis = obstacle.b_um - obstacle.a_um;
        out->away = obstacle.shape == OTF_SHAPE_CAPSULE && axis.norm() > 0
                        ? perpendicular(axis.normalized())
                        : Eigen::Vector3d::UnitX();
    }
    return true;
}

}  // namespace otf
