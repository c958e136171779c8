#include "trap/trap_model.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "physics/hydrodynamics.hpp"

namespace otf::trap {

double thermal_energy_pN_um(double temperature_c) {
    return constants::boltzmann_pN_um_per_K *
           (require_finite("temperature_c", temperature_c) + constants::zero_celsius_K);
}

otf_trap_options TrapModel::defaults() {
    otf_trap_options o{};
    o.struct_size = sizeof o;
    o.radius_um = 1.75;
    o.temperature_c = 20.0;
    o.height_um = 0.0;
    o.stiffness_x_pN_per_um = 10.0;
    o.stiffness_y_pN_per_um = 10.0;
    o.stiffness_z_pN_per_um = 2.5;
    o.escape_force_pN = 3.3;
    return o;
}

const std::array<FieldSpan, 8>& TrapModel::fields() {
    static const std::array<FieldSpan, 8> table = {
        OTF_FIELD(otf_trap_options, struct_size),
        OTF_FIELD(otf_trap_options, radius_um),
        OTF_FIELD(otf_trap_options, temperature_c),
        OTF_FIELD(otf_trap_options, height_um),
        OTF_FIELD(otf_trap_options, stiffness_x_pN_per_um),
        OTF_FIELD(otf_trap_options, stiffness_y_pN_per_um),
        OTF_FIELD(otf_trap_options, stiffness_z_pN_per_um),
        OTF_FIELD(otf_trap_options, escape_force_pN)};
    return table;
}

TrapModel::TrapModel(const otf_trap_options& options) : options_(options) {
    const double radius_um = require_positive("radius_um", options.radius_um);
    const double viscosity = physics::water_viscosity_pa_s(options.temperature_c);
    const double gamma0 = physics::stokes_drag_pN_s_per_um(radius_um, viscosity);
    const double height_um = require_non_negative("height_um", options.height_um);
    // physics.md section 6: Faxen parallel to the glass, Brenner perpendicular; none in bulk.
    const double parallel = height_um == 0.0 ? 1.0 : physics::faxen_parallel(radius_um, height_um);
    const double perpendicular =
        height_um == 0.0 ? 1.0 : physics::brenner_perpendicular(radius_um, height_um);
    drag_ = {gamma0 * parallel, gamma0 * parallel, gamma0 * perpendicular};
    stiffness_ = {require_positive("stiffness_x_pN_per_um", options.stiffness_x_pN_per_um),
                  require_positive("stiffness_y_pN_per_um", options.stiffness_y_pN_per_um),
                  require_positive("stiffness_z_pN_per_um", options.stiffness_z_pN_per_um)};
    s_max_pN_ = require_positive("escape_force_pN", options.escape_force_pN) * std::sqrt(std::exp(1.0));
    kT_pN_um_ = trap::thermal_energy_pN_um(options.temperature_c);
}

namespace {
Vec3 require_finite_point(const char* name, const Vec3& p) {
    for (double v : p)
        if (!std::isfinite(v)) throw Error(OTF_E_INVALID_ARG, std::string(name) + " is not finite");
    return p;
}
}  // namespace

// Gaussian well (otforce/trap.h): F = -K d exp(-s^2 / (2 s_max^2)), s = |K d|.
Vec3 TrapModel::restoring_force_pN(const Vec3& offset_um) const {
    require_finite_point("offset_um", offset_um);
    Vec3 linear{};
    double s2 = 0.0;
    for (int i = 0; i < 3; ++i) {
        linear[i] = -stiffness_[i] * offset_um[i];
        s2 += linear[i] * linear[i];
    }
    const double profile = std::exp(-s2 / (2.0 * s_max_pN_ * s_max_pN_));
    for (double& f : linear) f *= profile;
    return linear;
}

Vec3 TrapModel::drag_pN(const Vec3& stage_velocity_um_s) const {
    require_finite_point("stage_velocity_um_s", stage_velocity_um_s);
    return {drag_[0] * stage_velocity_um_s[0], drag_[1] * stage_velocity_um_s[1],
            drag_[2] * stage_velocity_um_s[2]};
}

bool TrapModel::escaped(const Vec3& offset_um) const {
    require_finite_point("offset_um", offset_um);
    double s2 = 0.0;
    for (int i = 0; i < 3; ++i) s2 += std::pow(stiffness_[i] * offset_um[i], 2);
    return s2 > s_max_pN_ * s_max_pN_;
}

// Euler-Maruyama for gamma dd/dt = F(d) + gamma v + sqrt(2 kT gamma) xi (otforce/trap.h).
Vec3 TrapModel::step(const Vec3& offset_um, const Vec3& stage_velocity_um_s, double dt_s) {
    require_positive("dt_s", dt_s);
    for (int i = 0; i < 3; ++i) {
        if (dt_s * stiffness_[i] / drag_[i] > 0.2) {
            char text[200];
            std::snprintf(text, sizeof text,
                          "dt_s (%g) is too long for this trap: it must be at most 0.2 of the "
                          "relaxation time gamma/kappa (%g s) on every axis",
                          dt_s, drag_[i] / stiffness_[i]);
            throw Error(OTF_E_DOMAIN, text);
        }
    }
    const Vec3 force = restoring_force_pN(offset_um);
    const Vec3 drag = drag_pN(stage_velocity_um_s);
    Vec3 next{};
    for (int i = 0; i < 3; ++i) {
        const double diffusion_um2_s = kT_pN_um_ / drag_[i];  // Einstein: D = kT / gamma
        next[i] = offset_um[i] + (force[i] + drag[i]) / drag_[i] * dt_s +
                  std::sqrt(2.0 * diffusion_um2_s * dt_s) * random_.normal();
    }
    return next;
}

}  // namespace otf::trap
