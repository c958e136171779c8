#include "scene/scene.hpp"

#include <cmath>
#include <string>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace otf {

namespace {
using constants::pi;

std::string id_text(std::int32_t id) { return "id " + std::to_string(id); }

// The name is made only for a message, so that checking a valid point allocates nothing.
template <class Name>
Eigen::Vector3d checked_point(Name name, const double* xyz) {
    if (xyz == nullptr) throw Error(OTF_E_NULL, name() + " is NULL");
    const Eigen::Vector3d p(xyz[0], xyz[1], xyz[2]);
    if (!p.allFinite()) throw Error(OTF_E_INVALID_ARG, name() + " holds a NaN or Inf coordinate");
    if (p.cwiseAbs().maxCoeff() > Scene::coordinate_limit_um)
        throw Error(OTF_E_DOMAIN, name() + " lies more than 1 m from the origin");
    return p;
}
}  // namespace

Eigen::Vector3d require_point(const char* name, const double* xyz) {
    return checked_point([&] { return std::string(name); }, xyz);
}

Eigen::Vector3d require_point(const char* array_name, std::size_t index, const double* xyz) {
    return checked_point([&] { return std::string(array_name) + "[" + std::to_string(index) + "]"; },
                         xyz);
}

otf_scene_options Scene::defaults() {
    otf_scene_options o{};
    o.struct_size = sizeof o;
    o.spatial_index = OTF_INDEX_GRID;
    return o;
}

const std::array<FieldSpan, 2>& Scene::fields() {
    static const std::array<FieldSpan, 2> table = {
        OTF_FIELD(otf_scene_options, struct_size),
        OTF_FIELD(otf_scene_options, spatial_index),
    };
    return table;
}

Scene::Scene(const otf_scene_options& options)
    : options_(options),
      store_(std::make_shared<Store>(std::make_unique<const SceneSnapshot>())) {
    if (options.spatial_index != OTF_INDEX_GRID && options.spatial_index != OTF_INDEX_NONE)
        throw Error(OTF_E_INVALID_ARG, "spatial_index is " + std::to_string(options.spatial_index) +
                                           "; it must be an otf_spatial_index");
}

Obstacle& Scene::find(std::int32_t id) {
    const auto it = index_of_.find(id);
    if (it == index_of_.end())
        throw Error(OTF_E_INVALID_ARG, "the scene has no object with " + id_text(id));
    return objects_[it->second];
}

void Scene::add(const Obstacle& object) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (index_of_.count(object.id) != 0)
        throw Error(OTF_E_INVALID_ARG, "the scene already has an object with " + id_text(object.id));
    index_of_[object.id] = objects_.size();
    objects_.push_back(object);
}

void Scene::move(std::int32_t id, const Eigen::Vector3d& centre_um) {
    std::lock_guard<std::mutex> lock(mutex_);
    find(id).move_to(centre_um);
}

void Scene::remove(std::int32_t id) {
    std::lock_guard<std::mutex> lock(mutex_);
    find(id);  // refuses an unknown id before anything changes
    const std::size_t index = index_of_[id];
    if (has_trapped_ && trapped_id_ == id) has_trapped_ = false;
    if (has_pattern_ && anchor_id_ == id) has_pattern_ = has_site_ = false;
    // Keep the vector dense: the last object takes the removed one's place.
    objects_[index] = objects_.back();
    index_of_[objects_[index].id] = index;
    objects_.pop_back();
    index_of_.erase(id);
}

void Scene::set_trapped(std::int32_t id) {
    std::lock_guard<std::mutex> lock(mutex_);
    Obstacle& sphere = find(id);
    if (sphere.shape != OTF_SHAPE_SPHERE)
        throw Error(OTF_E_INVALID_ARG, "only a sphere can be trapped; " + id_text(id) + " is not one");
    if (sphere.role == OTF_ROLE_ANCHOR)
        throw Error(OTF_E_INVALID_ARG, id_text(id) + " is an anchor, fixed to the coverslip");
    if (has_trapped_ && trapped_id_ != id) find(trapped_id_).role = OTF_ROLE_MOBILE;
    sphere.role = OTF_ROLE_TRAPPED;
    has_trapped_ = true;
    trapped_id_ = id;
}

void Scene::set_goal(const Eigen::Vector3d& goal_um) {
    std::lock_guard<std::mutex> lock(mutex_);
    goal_um_ = goal_um;
    has_goal_ = true;
    has_site_ = false;  // an explicit goal replaces a selected binding site
}

void Scene::set_pattern(std::int32_t anchor_id, std::vector<double> angles_deg) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (double a : angles_deg) require_finite("angles_deg", a);
    has_site_ = false;
    if (angles_deg.empty()) {
        has_pattern_ = false;
        return;
    }
    if (find(anchor_id).role != OTF_ROLE_ANCHOR)
        throw Error(OTF_E_INVALID_ARG, id_text(anchor_id) + " is not an anchor sphere");
    anchor_id_ = anchor_id;
    angles_deg_ = std::move(angles_deg);
    has_pattern_ = true;
}

void Scene::select_site(std::size_t index) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!has_pattern_) throw Error(OTF_E_INVALID_ARG, "the scene has no binding pattern");
    if (!has_trapped_) throw Error(OTF_E_INVALID_ARG, "a binding site needs a trapped sphere");
    if (index >= angles_deg_.size())
        throw Error(OTF_E_INVALID_ARG, "site " + std::to_string(index) + " does not exist; the pattern has " +
                                           std::to_string(angles_deg_.size()));
    site_index_ = index;
    has_site_ = true;
}

void Scene::commit() {
    auto next = std::make_unique<SceneSnapshot>();
    std::lock_guard<std::mutex> lock(mutex_);
    next->obstacles.reserve(objects_.size());
    for (const Obstacle& o : objects_) {
        if (o.role == OTF_ROLE_TRAPPED) {
            next->has_trapped = true;
            next->trapped_radius_um = o.radius_um;
            continue;
        }
        next->obstacles.push_back(o);
        next->max_obstacle_radius_um = std::max(next->max_obstacle_radius_um, o.radius_um);
    }
    if (next->has_trapped && has_pattern_) {
        // physics.md section 5: site = anchor + (r_anchor + r_mobile) (cos theta, sin theta, 0).
        const Obstacle& anchor = find(anchor_id_);
        for (std::size_t k = 0; k < angles_deg_.size(); ++k) {
            const double theta = angles_deg_[k] * pi / 180.0;
            const Eigen::Vector3d direction(std::cos(theta), std::sin(theta), 0.0);
            next->binding_sites_um.push_back(
                anchor.a_um + (anchor.radius_um + next->trapped_radius_um) * direction);
            if (has_site_ && k == site_index_) {
                next->has_binding_line = true;
                next->binding_line = {anchor.a_um, direction, anchor.radius_um, anchor.id};
                next->has_goal = true;
                next->goal_um = next->binding_sites_um.back();
            }
        }
    }
    if (!next->has_binding_line && has_goal_) {
        next->has_goal = true;
        next->goal_um = goal_um_;
    }
    // One cell spans an influence radius at the paper's factor of 1.2 (physics.md section 3), so
    // a tick visits about 3 x 3 cells.
    const double cell_um = options_.spatial_index == OTF_INDEX_NONE
                               ? HUGE_VAL  // one cell holding everything
                               : 1.2 * (next->trapped_radius_um + next->max_obstacle_radius_um);
    next->grid.build(next->obstacles, std::max(cell_um, 0.1));
    store_->publish(std::move(next));
}

}  // namespace otf
