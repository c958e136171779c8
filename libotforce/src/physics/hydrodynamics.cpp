#include "physics/hydrodynamics.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace otf::physics {

namespace {

using constants::pi;

// x = r/h for a sphere of radius r whose centre is h above the glass; h <= r would put the
// sphere into the glass, where no wall formula applies.
double wall_ratio(double radius_um, double height_um) {
    require_positive("radius_um", radius_um);
    require_positive("height_um", height_um);
    if (!(height_um > radius_um)) {
        char text[160];
        std::snprintf(text, sizeof text,
                      "height_um (%g) must exceed radius_um (%g): the centre of the sphere "
                      "is at or below one radius from the glass",
                      height_um, radius_um);
        throw Error(OTF_E_DOMAIN, text);
    }
    return radius_um / height_um;
}

// The correction is 1/denominator; a denominator that reaches zero or less (rounding at
// contact) has no finite, physical answer.
double correction(double denominator, double height_um, double radius_um) {
    const double factor = 1.0 / denominator;
    if (!(denominator > 0.0) || !std::isfinite(factor)) {
        char text[160];
        std::snprintf(text, sizeof text,
                      "height_um (%.17g) is too close to radius_um (%g) for a finite wall "
                      "correction",
                      height_um, radius_um);
        throw Error(OTF_E_DOMAIN, text);
    }
    return factor;
}

}  // namespace

// Huber et al. (2009), J. Phys. Chem. Ref. Data 38, 101: liquid water at 0.1 MPa,
// eta = 1 uPa*s * sum a_i (T / 300 K)^b_i (physics.md section 6). We accept 0-100 C.
double water_viscosity_pa_s(double temperature_c) {
    require_finite("temperature_c", temperature_c);
    if (temperature_c < 0.0 || temperature_c > 100.0) {
        char text[128];
        std::snprintf(text, sizeof text,
                      "temperature_c is %g; liquid water is modelled from 0 to 100 C",
                      temperature_c);
        throw Error(OTF_E_DOMAIN, text);
    }
    static constexpr double a[] = {280.68, 511.45, 61.131, 0.45903};
    static constexpr double b[] = {-1.9, -7.7, -19.6, -40.0};
    const double t = (temperature_c + constants::zero_celsius_K) / 300.0;
    double sum = 0.0;
    for (int i = 0; i < 4; ++i) sum += a[i] * std::pow(t, b[i]);
    return sum * 1e-6;
}

// Stokes: gamma0 = 6 pi eta r (paper section 5). With eta in Pa*s and r in um the product
// is in 1e-6 N*s/m, which is exactly pN*s/um.
double stokes_drag_pN_s_per_um(double radius_um, double viscosity_pa_s) {
    require_positive("radius_um", radius_um);
    require_positive("viscosity_pa_s", viscosity_pa_s);
    return 6.0 * pi * viscosity_pa_s * radius_um;
}

// Faxen's law for motion parallel to the wall (physics.md section 6; Svoboda and Block 1994):
// gamma/gamma0 = 1 / (1 - 9/16 x + 1/8 x^3 - 45/256 x^4 - 1/16 x^5), x = r/h.
double faxen_parallel(double radius_um, double height_um) {
    const double x = wall_ratio(radius_um, height_um);
    const double x3 = x * x * x;
    const double denominator =
        1.0 - 9.0 / 16.0 * x + x3 / 8.0 - 45.0 / 256.0 * x3 * x - x3 * x * x / 16.0;
    return correction(denominator, height_um, radius_um);
}

// Brenner (1961) for motion perpendicular to the wall, in the closed form of Schaffer,
// Norrelykke and Howard (2007), Langmuir 23, 3654 (physics.md section 6):
// gamma/gamma0 = 1 / (1 - 9/8 x + 1/2 x^3 - 57/100 x^4 + 1/5 x^5 + 7/200 x^11 - 1/25 x^12).
double brenner_perpendicular(double radius_um, double height_um) {
    const double x = wall_ratio(radius_um, height_um);
    const double x3 = x * x * x;
    const double x4 = x3 * x;
    const double x11 = x4 * x4 * x3;
    const double denominator = 1.0 - 9.0 / 8.0 * x + x3 / 2.0 - 57.0 / 100.0 * x4 +
                               x4 * x / 5.0 + 7.0 / 200.0 * x11 - x11 * x / 25.0;
    return correction(denominator, height_um, radius_um);
}

// Escape-force method (Visscher, Gross and Block 1996; paper section 5): far from the
// glass the trap lets go when Stokes drag gamma0 * v reaches the escape force.
double escape_force_pN(double escape_speed_um_s, double radius_um, double viscosity_pa_s) {
    require_non_negative("escape_speed_um_s", escape_speed_um_s);
    return stokes_drag_pN_s_per_um(radius_um, viscosity_pa_s) * escape_speed_um_s;
}

// Near the glass the drag per unit speed grows by Faxen's factor, so the same escape force
// is reached at v_bulk / f(h) (paper section 5: 100 / 2.36 = 42 um/s).
double max_safe_speed_um_s(double bulk_escape_speed_um_s, double radius_um, double height_um) {
    require_non_negative("bulk_escape_speed_um_s", bulk_escape_speed_um_s);
    return bulk_escape_speed_um_s / faxen_parallel(radius_um, height_um);
}

}  // namespace otf::physics
