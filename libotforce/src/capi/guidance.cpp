// C entry points of otforce/guidance.h, otforce/governor.h and otforce/planner.h.
#include <cstring>
#include <memory>

#include "capi/guard.hpp"
#include "capi/handles.hpp"
#include "frames/frames.hpp"
#include "guidance/governor.hpp"
#include "guidance/guidance.hpp"
#include "guidance/planner.hpp"
#include "otforce/governor.h"
#include "otforce/guidance.h"
#include "otforce/planner.h"
#include "scene/scene.hpp"

// Shared: a teleop or session that takes these handles keeps them alive (common.h).
struct otf_guidance {
    std::shared_ptr<otf::Guidance> guidance;
    otf::HandleError error;
};

struct otf_governor {
    std::shared_ptr<otf::Governor> governor;
    otf::HandleError error;
};

namespace {

constexpr const char* guidance_options_name = "otf_guidance_options";
constexpr const char* forces_name = "otf_guidance_forces";
constexpr const char* governor_options_name = "otf_governor_options";
constexpr const char* plan_options_name = "otf_plan_options";
constexpr const char* plan_result_name = "otf_plan_result";

// One tick into *forces, which is all zero with OTF_GUIDANCE_ZEROED on any error (the
// safety rule of guidance.h); shared by the struct and the flat entry points.
int evaluate_tick(const char* function, otf_guidance_forces* forces, otf_guidance* guidance,
                  const double trapped_um[3], const double stylus_velocity_mm_s[3], double time_s) {
    const int status = otf::capi::guard(function, otf::capi::error_of(guidance), [&] {
        const Eigen::Vector3d p = otf::require_point("trapped_um", trapped_um);
        otf::capi::require("stylus_velocity_mm_s", stylus_velocity_mm_s);
        otf::capi::require("guidance", guidance)
            ->guidance->evaluate(forces, p, Eigen::Map<const Eigen::Vector3d>(stylus_velocity_mm_s),
                                time_s);
    });
    if (status != OTF_OK) {
        *forces = otf_guidance_forces{};
        forces->flags = OTF_GUIDANCE_ZEROED;
    }
    return status;
}

}  // namespace

const std::shared_ptr<otf::Guidance>& otf::capi::guidance_of(otf_guidance* guidance) {
    return guidance->guidance;
}
const std::shared_ptr<otf::Governor>& otf::capi::governor_of(otf_governor* governor) {
    return governor->governor;
}

extern "C" {

// --- guidance -------------------------------------------------------------------------

OTF_API int otf_guidance_options_init(otf_guidance_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(guidance_options_name, otf::capi::require("opts", opts), struct_size,
                           otf::Guidance::defaults(), otf::Guidance::fields());
    });
}

OTF_API int otf_guidance_new(otf_guidance** out, const otf_scene* scene, const otf_frames* frames,
                             const otf_guidance_options* opts) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        const otf::Scene& s = otf::capi::scene_of(otf::capi::require("scene", scene));
        const double mm_per_um = otf::capi::frames_of(otf::capi::require("frames", frames))
                                     .scale(OTF_FRAME_SAMPLE_UM, OTF_FRAME_HAPTIC_MM);
        const otf_guidance_options options = otf::read_options(
            guidance_options_name, opts, otf::Guidance::defaults(), otf::Guidance::fields());
        *out = new otf_guidance{std::make_shared<otf::Guidance>(s.store(), mm_per_um, options), {}};
    });
}

OTF_API void otf_guidance_free(otf_guidance* guidance) { delete guidance; }

OTF_API int otf_guidance_get_options(otf_guidance_options* opts, const otf_guidance* guidance) {
    return otf::capi::guard(__func__, otf::capi::error_of(guidance), [&] {
        otf::capi::require("guidance", guidance);
        otf::capi::require("opts", opts);
        otf::write_options(guidance_options_name, opts, opts->struct_size,
                           guidance->guidance->options(), otf::Guidance::fields());
    });
}

OTF_API int otf_guidance_engage(otf_guidance* guidance, double time_s) {
    return otf::capi::guard(__func__, otf::capi::error_of(guidance), [&] {
        otf::capi::require("guidance", guidance)->guidance->engage(time_s);
    });
}

OTF_API int otf_guidance_disengage(otf_guidance* guidance) {
    return otf::capi::guard(__func__, otf::capi::error_of(guidance), [&] {
        otf::capi::require("guidance", guidance)->guidance->disengage();
    });
}

OTF_API int otf_guidance_evaluate(otf_guidance_forces* out, otf_guidance* guidance,
                                  const double trapped_um[3], const double stylus_velocity_mm_s[3],
                                  double time_s) {
    if (out == nullptr)
        return otf::capi::fail(otf::capi::error_of(guidance), __func__, OTF_E_NULL, "out is NULL");
    otf_guidance_forces forces{};
    const int status = otf::capi::guard(__func__, otf::capi::error_of(guidance), [&] {
        otf::check_struct_size(forces_name, out->struct_size, otf::Guidance::force_fields());
    });
    if (status != OTF_OK) return status;  // nowhere safe to write
    const int evaluated =
        evaluate_tick(__func__, &forces, guidance, trapped_um, stylus_velocity_mm_s, time_s);
    const int written = otf::capi::guard(__func__, otf::capi::error_of(guidance), [&] {
        otf::write_options(forces_name, out, out->struct_size, forces, otf::Guidance::force_fields());
    });
    return evaluated != OTF_OK ? evaluated : written;
}

OTF_API int otf_guidance_evaluate_flat(double* out_values, size_t out_capacity, uint32_t* out_flags,
                                       otf_guidance* guidance, const double trapped_um[3],
                                       const double stylus_velocity_mm_s[3], double time_s) {
    const int status = otf::capi::guard(__func__, otf::capi::error_of(guidance), [&] {
        otf::capi::require("out_values", out_values);
        otf::capi::require("out_flags", out_flags);
        otf::capi::require_capacity(out_capacity, OTF_GUIDANCE_FLAT_COUNT, "OTF_GUIDANCE_FLAT_COUNT");
    });
    if (status != OTF_OK) return status;  // nowhere safe to write
    otf_guidance_forces f{};
    const int evaluated =
        evaluate_tick(__func__, &f, guidance, trapped_um, stylus_velocity_mm_s, time_s);
    const struct {
        int at;
        const double* xyz;
    } vectors[] = {{OTF_GUIDANCE_FLAT_TOTAL, f.total_N},
                   {OTF_GUIDANCE_FLAT_FIELD, f.field_N},
                   {OTF_GUIDANCE_FLAT_FIXTURE, f.fixture_N},
                   {OTF_GUIDANCE_FLAT_DRAG, f.drag_N}};
    for (const auto& v : vectors) std::memcpy(out_values + v.at, v.xyz, 3 * sizeof(double));
    out_values[OTF_GUIDANCE_FLAT_POTENTIAL] = f.potential_N_mm;
    out_values[OTF_GUIDANCE_FLAT_RAMP] = f.ramp;
    out_values[OTF_GUIDANCE_FLAT_UNSATURATED] = f.unsaturated_N;
    *out_flags = f.flags;
    return evaluated;
}

OTF_API int otf_guidance_field(double* out_force_N, double* out_potential_N_mm,
                               otf_guidance* guidance, const double point_um[3]) {
    return otf::capi::guard(__func__, otf::capi::error_of(guidance), [&] {
        otf::capi::require("out_force_N", out_force_N);
        otf::capi::require("out_potential_N_mm", out_potential_N_mm);
        otf::Guidance& g = *otf::capi::require("guidance", guidance)->guidance;
        const otf::FieldSample sample =
            g.field_of(g.snapshot(), otf::require_point("point_um", point_um));
        otf::capi::put_xyz(out_force_N, sample.force_N);
        *out_potential_N_mm = sample.potential_N_mm;
    });
}

OTF_API int otf_guidance_damping(double* out_N_s_per_mm, const otf_guidance* guidance) {
    return otf::capi::guard(__func__, otf::capi::error_of(guidance), [&] {
        otf::capi::require("out_N_s_per_mm", out_N_s_per_mm);
        *out_N_s_per_mm = otf::capi::require("guidance", guidance)->guidance->damping_N_s_per_mm();
    });
}

OTF_API int otf_guidance_last_error_copy(char* buf, size_t buf_len, const otf_guidance* guidance) {
    if (guidance == nullptr) return OTF_E_NULL;
    return guidance->error.copy_to(buf, buf_len);
}

// --- governor -------------------------------------------------------------------------

OTF_API int otf_governor_options_init(otf_governor_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(governor_options_name, otf::capi::require("opts", opts), struct_size,
                           otf::Governor::defaults(), otf::Governor::fields());
    });
}

OTF_API int otf_governor_new(otf_governor** out, const double start_um[3],
                             const otf_governor_options* opts) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        const otf_governor_options options = otf::read_options(
            governor_options_name, opts, otf::Governor::defaults(), otf::Governor::fields());
        const Eigen::Vector3d start = otf::require_point("start_um", start_um);
        *out = new otf_governor{std::make_shared<otf::Governor>(start, options), {}};
    });
}

OTF_API void otf_governor_free(otf_governor* governor) { delete governor; }

OTF_API int otf_governor_step(double* out_stage_um, uint32_t* out_flags, otf_governor* governor,
                              const double target_um[3], double dt_s) {
    return otf::capi::guard(__func__, otf::capi::error_of(governor), [&] {
        otf::capi::require("out_stage_um", out_stage_um);
        otf::capi::require("out_flags", out_flags);
        otf::Governor& g = *otf::capi::require("governor", governor)->governor;
        const std::uint32_t flags = g.step(otf::require_point("target_um", target_um), dt_s);
        otf::capi::put_xyz(out_stage_um, g.position_um());
        *out_flags = flags;
    });
}

OTF_API int otf_governor_reset(otf_governor* governor, const double position_um[3]) {
    return otf::capi::guard(__func__, otf::capi::error_of(governor), [&] {
        otf::capi::require("governor", governor)
            ->governor->reset(otf::require_point("position_um", position_um));
    });
}

OTF_API int otf_governor_position(double* out_um, const otf_governor* governor) {
    return otf::capi::guard(__func__, otf::capi::error_of(governor), [&] {
        otf::capi::require("out_um", out_um);
        otf::capi::put_xyz(out_um,
                           otf::capi::require("governor", governor)->governor->position_um());
    });
}

OTF_API int otf_governor_last_error_copy(char* buf, size_t buf_len, const otf_governor* governor) {
    if (governor == nullptr) return OTF_E_NULL;
    return governor->error.copy_to(buf, buf_len);
}

// --- planner --------------------------------------------------------------------------

OTF_API int otf_plan_options_init(otf_plan_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(plan_options_name, otf::capi::require("opts", opts), struct_size,
                           otf::plan_defaults(), otf::plan_option_fields());
    });
}

OTF_API int otf_plan_path(double* out_xyz_um, size_t capacity, otf_plan_result* out_result,
                          otf_guidance* guidance, const double start_um[3],
                          const otf_plan_options* opts) {
    return otf::capi::guard(__func__, otf::capi::error_of(guidance), [&] {
        otf::capi::require("out_result", out_result);
        otf::check_struct_size(plan_result_name, out_result->struct_size, otf::plan_result_fields());
        otf::Guidance& g = *otf::capi::require("guidance", guidance)->guidance;
        const otf_plan_options options =
            otf::read_options(plan_options_name, opts, otf::plan_defaults(), otf::plan_option_fields());
        const otf::Plan plan = otf::plan_path(g, otf::require_point("start_um", start_um), options);
        const std::size_t n = plan.vertices_um.size();
        if (capacity < n)
            throw otf::Error(OTF_E_CAPACITY, "capacity is " + std::to_string(capacity) +
                                                 " points; the path has " + std::to_string(n));
        otf::capi::require("out_xyz_um", out_xyz_um);
        otf_plan_result result{};
        result.outcome = plan.outcome;
        result.vertex_count = static_cast<std::uint32_t>(n);
        result.iterations = plan.iterations;
        for (std::size_t k = 0; k < n; ++k) {
            otf::capi::put_xyz(out_xyz_um + 3 * k, plan.vertices_um[k]);
            if (k > 0) result.length_um += (plan.vertices_um[k] - plan.vertices_um[k - 1]).norm();
        }
        otf::capi::put_xyz(result.end_um, plan.vertices_um.back());
        otf::write_options(plan_result_name, out_result, out_result->struct_size, result,
                           otf::plan_result_fields());
    });
}

}  // extern "C"
