// C entry points of otforce/metrics.h.
#include <string>

#include "capi/guard.hpp"
#include "capi/handles.hpp"
#include "metrics/metrics.hpp"
#include "otforce/metrics.h"

extern "C" {

OTF_API int otf_metrics_trial(otf_trial_metrics* out, const otf_scene* scene, const double* t_s,
                              const double* trapped_xyz_um, size_t count) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        otf::check_struct_size("otf_trial_metrics", out->struct_size, otf::trial_metrics_fields());
        otf::capi::require("scene", scene);
        otf::capi::require("t_s", t_s);
        otf::capi::require("trapped_xyz_um", trapped_xyz_um);
        if (count > static_cast<size_t>(PTRDIFF_MAX) / (3 * sizeof(double)))
            throw otf::Error(OTF_E_INVALID_ARG, "count " + std::to_string(count) + " is larger than any array can be");
        const otf_trial_metrics metrics = otf::capi::scene_of(scene).store()->with_current(
            [&](const otf::SceneSnapshot& snap) {
                return otf::trial_metrics(snap, t_s, trapped_xyz_um, count);
            });
        otf::write_options("otf_trial_metrics", out, out->struct_size, metrics,
                           otf::trial_metrics_fields());
    });
}

}  // extern "C"
