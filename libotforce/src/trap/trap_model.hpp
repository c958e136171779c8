// The trap model of otforce/trap.h: a Gaussian well with a finite escape force, wall-
// corrected Stokes drag and overdamped Langevin dynamics (physics.md section 6).
#pragma once

#include <array>

#include "core/options.hpp"
#include "otforce/trap.h"
#include "trap/random.hpp"

namespace otf::trap {

using Vec3 = std::array<double, 3>;

// Boltzmann's constant times temperature, in pN um (1 J = 1e18 pN um).
double thermal_energy_pN_um(double temperature_c);

class TrapModel {
public:
    static otf_trap_options defaults();
    static const std::array<FieldSpan, 8>& fields();

    explicit TrapModel(const otf_trap_options& options);

    const otf_trap_options& options() const { return options_; }
    Vec3 restoring_force_pN(const Vec3& offset_um) const;
    Vec3 drag_pN(const Vec3& stage_velocity_um_s) const;
    bool escaped(const Vec3& offset_um) const;
    Vec3 step(const Vec3& offset_um, const Vec3& stage_velocity_um_s, double dt_s);
    void seed(std::uint64_t seed) { random_.reseed(seed); }
    const Vec3& stiffness_pN_per_um() const { return stiffness_; }
    const Vec3& drag_pN_s_per_um() const { return drag_; }  // wall-corrected, per axis
    double thermal_energy_pN_um() const { return kT_pN_um_; }
    double s_max_pN() const { return s_max_pN_; }  // |K d| at the force maximum

private:
    otf_trap_options options_;
    Vec3 stiffness_;  // pN/um per axis
    Vec3 drag_;       // pN s/um per axis, wall-corrected
    double s_max_pN_;  // |K d| at the force maximum
    double kT_pN_um_;
    Random random_;
};

}  // namespace otf::trap
