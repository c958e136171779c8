// The physical and rig constants, each stated once; every module takes them from here.
// Rig numbers are defaults of public option structs, not limits: each can be set per rig.
#pragma once

namespace otf::constants {

// Mathematics.
constexpr double pi = 3.14159265358979323846;
constexpr double degrees_per_radian = 180.0 / pi;

// Physics (physics.md section 6). Exact in the 2019 SI.
constexpr double boltzmann_J_per_K = 1.380649e-23;
// k_B in pN um / K: 1 J = 1e18 pN um.
constexpr double boltzmann_pN_um_per_K = boltzmann_J_per_K * 1e18;
constexpr double zero_celsius_K = 273.15;

// The rig of the paper (physics.md section 2).
constexpr double pixel_size_um = 0.200;           // one camera pixel in the sample
constexpr double image_px_per_haptic_mm = 3.0;    // 1 mm of stylus moves the sphere 3 px
constexpr double sample_um_per_haptic_mm = pixel_size_um * image_px_per_haptic_mm;  // 0.6
constexpr double force_max_N = 2.0;               // the displayed force cap
// physics.md section 4: the paper's drag, 2 N at the 70 mm/s stylus speed limit, and the
// largest damping a Phantom Omni renders stably (CHAI3D's device table: 5 N s/m).
constexpr double paper_damping_N_s_per_mm = force_max_N / 70.0;
constexpr double omni_max_damping_N_s_per_mm = 0.005;
// physics.md section 6: the paper's stage speed limit, its bulk escape speed of 100 um/s
// over Faxen's factor 2.36 at the working height h/r = 1.1. It *is* the escape speed there,
// so the paper-reproduction experiments use it and nothing else should by default.
constexpr double paper_max_speed_um_s = 42.4;
// physics.md section 4: a default speed limit must keep the bead trapped at full speed, so
// it is this fraction of the escape speed it is derived from (the margin covers thermal
// kicks and the ~20 % ramp-to-ramp scatter of escape speeds).
constexpr double safe_speed_fraction = 0.8;
constexpr double default_max_speed_um_s = safe_speed_fraction * paper_max_speed_um_s;  // 33.92

}  // namespace otf::constants
