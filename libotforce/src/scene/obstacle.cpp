#include "scene/obstacle.hpp"

#include <ccd/ccd.h>
#include <ccd/vec3.h>

#include <Eigen/Geometry>
#include <cmath>

namespace otf {

Eigen::Vector3d Obstacle::centre_um() const {
    return shape == OTF_SHAPE_CAPSULE ? Eigen::Vector3d(0.5 * (a_um + b_um)) : a_um;
}

void Obstacle::bounds(double margin_um, Eigen::Vector3d* lo, Eigen::Vector3d* hi) const {
    const Eigen::Vector3d grow = Eigen::Vector3d::Constant(radius_um + margin_um);
    switch (shape) {
        case OTF_SHAPE_CAPSULE:
            *lo = a_um.cwiseMin(b_um) - grow;
            *hi = a_um.cwiseMax(b_um) + grow;
            return;
        case OTF_SHAPE_BOX:
            *lo = a_um - b_um - grow;
            *hi = a_um + b_um + grow;
            return;
        case OTF_SHAPE_SPHERE:
            break;
    }
    *lo = a_um - grow;
    *hi = a_um + grow;
}

void Obstacle::move_to(const Eigen::Vector3d& centre_um) {
    const Eigen::Vector3d shift = centre_um - this->centre_um();
    a_um += shift;
    if (shape == OTF_SHAPE_CAPSULE) b_um += shift;
}

namespace {

// libccd support functions: the point of each convex object farthest along `dir`.
struct Ball {
    Eigen::Vector3d centre;
    double radius;
};

Eigen::Vector3d unit(const ccd_vec3_t* dir) {
    Eigen::Vector3d d(ccdVec3X(dir), ccdVec3Y(dir), ccdVec3Z(dir));
    const double n = d.norm();
    return n > 0 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitX();
}

void put(ccd_vec3_t* out, const Eigen::Vector3d& v) { ccdVec3Set(out, v.x(), v.y(), v.z()); }

void ball_support(const void* object, const ccd_vec3_t* dir, ccd_vec3_t* out) {
    const Ball* ball = static_cast<const Ball*>(object);
    put(out, ball->centre + ball->radius * unit(dir));
}

void obstacle_support(const void* object, const ccd_vec3_t* dir, ccd_vec3_t* out) {
    const Obstacle* o = static_cast<const Obstacle*>(object);
    const Eigen::Vector3d d = unit(dir);
    Eigen::Vector3d core;
    if (o->shape == OTF_SHAPE_CAPSULE) {
        core = (o->b_um - o->a_um).dot(d) > 0 ? o->b_um : o->a_um;
    } else if (o->shape == OTF_SHAPE_BOX) {
        core = o->a_um + o->b_um.cwiseProduct(Eigen::Vector3d(d.x() >= 0 ? 1 : -1,
                                                              d.y() >= 0 ? 1 : -1,
                                                              d.z() >= 0 ? 1 : -1));
    } else {
        core = o->a_um;
    }
    put(out, core + o->radius_um * d);
}

void ball_centre(const void* object, ccd_vec3_t* out) {
    put(out, static_cast<const Ball*>(object)->centre);
}

void obstacle_centre(const void* object, ccd_vec3_t* out) {
    put(out, static_cast<const Obstacle*>(object)->centre_um());
}

}  // namespace

bool proximity(const Obstacle& obstacle, const Eigen::Vector3d& p, double reach_um,
               Proximity* out) {
    if (obstacle.shape == OTF_SHAPE_SPHERE) {
        const Eigen::Vector3d offset = p - obstacle.a_um;
        const double g = offset.norm();
        if (!(g < reach_um)) return false;
        out->core_distance_um = g;
        // At coincident centres any direction is as good; x keeps the force finite.
        out->away = g > 0 ? Eigen::Vector3d(offset / g) : Eigen::Vector3d::UnitX();
        return true;
    }
    // The ball of radius reach - r_o about p overlaps the object exactly when the core is
    // nearer than reach; MPR's depth then gives the distance: g = reach - depth.
    const Ball ball{p, reach_um - obstacle.radius_um};
    if (!(ball.radius > 0)) return false;
    ccd_t ccd;
    CCD_INIT(&ccd);
    ccd.support1 = obstacle_support;
    ccd.support2 = ball_support;
    ccd.center1 = obstacle_centre;
    ccd.center2 = ball_centre;
    ccd.max_iterations = 100;
    ccd.mpr_tolerance = 1e-9 * reach_um;
    ccd_real_t depth = 0;
    ccd_vec3_t dir, pos;
    if (ccdMPRPenetration(&obstacle, &ball, &ccd, &depth, &dir, &pos) != 0) return false;
    // dir is the direction to translate the ball (obj2) out of the object: away from it.
    out->core_distance_um = std::max(0.0, reach_um - depth);
    out->away = unit(&dir);
    return true;
}

}  // namespace otf
