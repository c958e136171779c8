// C entry points of otforce/scene.h.
#include <memory>
#include <string>

#include "capi/guard.hpp"
#include "capi/handles.hpp"
#include "otforce/scene.h"
#include "scene/scene.hpp"

struct otf_scene {
    std::shared_ptr<otf::Scene> scene;
    otf::HandleError error;
};

namespace {

// Runs body(scene) on a non-NULL scene, recording failures on it.
template <class Body>
int on_scene(const char* function, const otf_scene* handle, Body&& body) noexcept {
    return otf::capi::guard(function, otf::capi::error_of(handle), [&] {
        body(*otf::capi::require("scene", handle)->scene);
    });
}

double require_radius(double radius_um) {
    otf::require_positive("radius_um", radius_um);
    if (radius_um > otf::Scene::coordinate_limit_um)
        throw otf::Error(OTF_E_DOMAIN, "radius_um is larger than 1 m");
    return radius_um;
}

}  // namespace

otf::Scene& otf::capi::scene_of(const otf_scene* scene) {
    return *scene->scene;
}

otf_scene* otf::capi::scene_handle(std::shared_ptr<Scene> scene) {
    return new otf_scene{std::move(scene), {}};
}

extern "C" {

constexpr const char* scene_options_name = "otf_scene_options";

OTF_API int otf_scene_options_init(otf_scene_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(scene_options_name, otf::capi::require("opts", opts), struct_size,
                           otf::Scene::defaults(), otf::Scene::fields());
    });
}

OTF_API int otf_scene_new(otf_scene** out, const otf_scene_options* opts) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        *out = otf::capi::scene_handle(std::make_shared<otf::Scene>(otf::read_options(
            scene_options_name, opts, otf::Scene::defaults(), otf::Scene::fields())));
    });
}

OTF_API void otf_scene_free(otf_scene* scene) { delete scene; }

OTF_API int otf_scene_add_sphere(otf_scene* scene, int32_t id, int32_t role,
                                 const double center_um[3], double radius_um) {
    return on_scene(__func__, scene, [&](otf::Scene& s) {
        if (role != OTF_ROLE_ANCHOR && role != OTF_ROLE_MOBILE && role != OTF_ROLE_OBSTACLE)
            throw otf::Error(OTF_E_INVALID_ARG,
                             "role is " + std::to_string(role) +
                                 "; it must be OTF_ROLE_ANCHOR, _MOBILE or _OBSTACLE "
                                 "(trap a sphere with otf_scene_set_trapped)");
        otf::Obstacle o;
        o.id = id;
        o.role = static_cast<otf_role>(role);
        o.shape = OTF_SHAPE_SPHERE;
        o.a_um = otf::require_point("center_um", center_um);
        o.radius_um = require_radius(radius_um);
        s.add(o);
    });
}

OTF_API int otf_scene_add_capsule(otf_scene* scene, int32_t id, const double end_a_um[3],
                                  const double end_b_um[3], double radius_um) {
    return on_scene(__func__, scene, [&](otf::Scene& s) {
        otf::Obstacle o;
        o.id = id;
        o.shape = OTF_SHAPE_CAPSULE;
        o.a_um = otf::require_point("end_a_um", end_a_um);
        o.b_um = otf::require_point("end_b_um", end_b_um);
        o.radius_um = require_radius(radius_um);
        s.add(o);
    });
}

OTF_API int otf_scene_add_box(otf_scene* scene, int32_t id, const double center_um[3],
                              const double half_extent_um[3]) {
    return on_scene(__func__, scene, [&](otf::Scene& s) {
        otf::Obstacle o;
        o.id = id;
        o.shape = OTF_SHAPE_BOX;
        o.a_um = otf::require_point("center_um", center_um);
        o.b_um = otf::require_point("half_extent_um", half_extent_um);
        if (!(o.b_um.array() > 0).all())
            throw otf::Error(OTF_E_DOMAIN, "every half_extent_um must be positive");
        s.add(o);
    });
}

OTF_API int otf_scene_move(otf_scene* scene, int32_t id, const double center_um[3]) {
    return on_scene(__func__, scene, [&](otf::Scene& s) {
        s.move(id, otf::require_point("center_um", center_um));
    });
}

OTF_API int otf_scene_remove(otf_scene* scene, int32_t id) {
    return on_scene(__func__, scene, [&](otf::Scene& s) { s.remove(id); });
}

OTF_API int otf_scene_set_trapped(otf_scene* scene, int32_t id) {
    return on_scene(__func__, scene, [&](otf::Scene& s) { s.set_trapped(id); });
}

OTF_API int otf_scene_set_goal(otf_scene* scene, const double goal_um[3]) {
    return on_scene(__func__, scene, [&](otf::Scene& s) {
        s.set_goal(otf::require_point("goal_um", goal_um));
    });
}

OTF_API int otf_scene_set_pattern(otf_scene* scene, int32_t anchor_id, const double* angles_deg,
                                  size_t count) {
    return on_scene(__func__, scene, [&](otf::Scene& s) {
        if (count > 0) otf::capi::require("angles_deg", angles_deg);
        if (count > 4096) throw otf::Error(OTF_E_INVALID_ARG, "a pattern has at most 4096 angles");
        s.set_pattern(anchor_id, std::vector<double>(angles_deg, angles_deg + count));
    });
}

OTF_API int otf_scene_select_site(otf_scene* scene, size_t index) {
    return on_scene(__func__, scene, [&](otf::Scene& s) { s.select_site(index); });
}

OTF_API int otf_scene_commit(otf_scene* scene) {
    return on_scene(__func__, scene, [&](otf::Scene& s) { s.commit(); });
}

OTF_API int otf_scene_binding_sites(double* out_xyz_um, size_t capacity, size_t* out_count,
                                    const otf_scene* scene) {
    return on_scene(__func__, scene, [&](otf::Scene& s) {
        otf::capi::require("out_count", out_count);
        s.store()->with_current([&](const otf::SceneSnapshot& snap) {
            const auto& sites = snap.binding_sites_um;
            if (sites.empty())
                throw otf::Error(OTF_E_INVALID_ARG,
                                 "the committed scene has no binding sites (it needs a trapped "
                                 "sphere and a pattern)");
            if (capacity < sites.size())
                throw otf::Error(OTF_E_CAPACITY, "capacity is " + std::to_string(capacity) +
                                                     " points; " + std::to_string(sites.size()) +
                                                     " are needed");
            otf::capi::require("out_xyz_um", out_xyz_um);
            for (std::size_t k = 0; k < sites.size(); ++k)
                otf::capi::put_xyz(out_xyz_um + 3 * k, sites[k]);
            *out_count = sites.size();
            return 0;
        });
    });
}

OTF_API int otf_scene_contacts(int32_t* out_ids, double* out_depth_um, double* out_normal_xyz,
                               size_t capacity, size_t* out_count, const otf_scene* scene,
                               const double center_um[3], double radius_um) {
    return on_scene(__func__, scene, [&](otf::Scene& s) {
        otf::capi::require("out_count", out_count);
        const Eigen::Vector3d c = otf::require_point("center_um", center_um);
        const double r = require_radius(radius_um);
        s.store()->with_current([&](const otf::SceneSnapshot& snap) {
            struct Hit {
                std::int32_t id;
                double depth_um;
                Eigen::Vector3d normal;
            };
            std::vector<Hit> hits;
            snap.grid.visit(c, r + snap.max_obstacle_radius_um, [&](std::uint32_t i) {
                const otf::Obstacle& o = snap.obstacles[i];
                otf::Proximity near;
                const double contact_um = r + o.radius_um;
                if (otf::proximity(o, c, contact_um, &near))
                    hits.push_back({o.id, contact_um - near.core_distance_um, near.away});
            });
            if (capacity < hits.size())
                throw otf::Error(OTF_E_CAPACITY, "capacity is " + std::to_string(capacity) + "; " +
                                                     std::to_string(hits.size()) +
                                                     " contacts are needed");
            if (!hits.empty()) {
                otf::capi::require("out_ids", out_ids);
                otf::capi::require("out_depth_um", out_depth_um);
                otf::capi::require("out_normal_xyz", out_normal_xyz);
            }
            for (std::size_t k = 0; k < hits.size(); ++k) {
                out_ids[k] = hits[k].id;
                out_depth_um[k] = hits[k].depth_um;
                otf::capi::put_xyz(out_normal_xyz + 3 * k, hits[k].normal);
            }
            *out_count = hits.size();
            return 0;
        });
    });
}

OTF_API int otf_scene_last_error_copy(char* buf, size_t buf_len, const otf_scene* scene) {
    if (scene == nullptr) return OTF_E_NULL;
    return scene->error.copy_to(buf, buf_len);
}

}  // extern "C"
