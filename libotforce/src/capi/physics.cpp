// C entry points of otforce/physics.h.
#include "capi/guard.hpp"
#include "otforce/physics.h"
#include "physics/hydrodynamics.hpp"

namespace {

// The physics calls share one shape: compute a double, write it only on success.
template <class Compute>
int scalar(const char* function, double* out, Compute&& compute) noexcept {
    return otf::capi::guard(function, nullptr, [&] {
        otf::capi::require("out", out);
        *out = compute();
    });
}

}  // namespace

extern "C" {

OTF_API int otf_physics_water_viscosity(double* out_viscosity_pa_s, double temperature_c) {
    return scalar(__func__, out_viscosity_pa_s,
                  [&] { return otf::physics::water_viscosity_pa_s(temperature_c); });
}

OTF_API int otf_physics_stokes_drag(double* out_drag_pN_s_per_um, double radius_um,
                                    double viscosity_pa_s) {
    return scalar(__func__, out_drag_pN_s_per_um, [&] {
        return otf::physics::stokes_drag_pN_s_per_um(radius_um, viscosity_pa_s);
    });
}

OTF_API int otf_physics_wall_factor(double* out_factor, int wall_motion, double radius_um,
                                    double height_um) {
    return scalar(__func__, out_factor, [&] {
        switch (wall_motion) {
            case OTF_WALL_PARALLEL: return otf::physics::faxen_parallel(radius_um, height_um);
            case OTF_WALL_PERPENDICULAR:
                return otf::physics::brenner_perpendicular(radius_um, height_um);
        }
        throw otf::Error(OTF_E_INVALID_ARG,
                         "wall_motion is " + std::to_string(wall_motion) +
                             "; it must be OTF_WALL_PARALLEL or OTF_WALL_PERPENDICULAR");
    });
}

OTF_API int otf_physics_escape_force(double* out_force_pN, double escape_speed_um_s,
                                     double radius_um, double viscosity_pa_s) {
    return scalar(__func__, out_force_pN, [&] {
        return otf::physics::escape_force_pN(escape_speed_um_s, radius_um, viscosity_pa_s);
    });
}

OTF_API int otf_physics_max_safe_speed(double* out_speed_um_s, double bulk_escape_speed_um_s,
                                       double radius_um, double height_um) {
    return scalar(__func__, out_speed_um_s, [&] {
        return otf::physics::max_safe_speed_um_s(bulk_escape_speed_um_s, radius_um, height_um);
    });
}

}  // extern "C"
