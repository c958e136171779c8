// The paper's two experiments (section 8) run in simulation: a simulated operator at the
// haptic device, with visual feedback only (V: the display shows no force) or with
// haptics (V+H), through the library's guidance, governor and teleoperation tick.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/operator.hpp"

namespace otf::sim {

enum class Condition { visual, visual_haptic };

// Experiment I (section 8.1): four mobile spheres at the coverslip's corners steered past
// obstacles to binding sites around a central anchor, in a virtual scene (the sphere is
// where the stage puts it). One trial = all four spheres; the six measures of Fig. 10.
struct ExperimentOneTrial {
    double completion_time_s = 0;
    double steering_contact_s = 0;
    double steering_max_penetration_um = 0;
    double binding_contact_s = 0;
    double binding_max_penetration_um = 0;
    double binding_max_angle_deg = 0;
};

ExperimentOneTrial run_experiment_one(Condition condition, std::uint64_t seed,
                                      const OperatorParams& hand);

// Experiment II (section 8.2): two mobile spheres bound left and right of an anchor to
// form a horizontal line, on the simulated rig: the bead sits in a trap of finite
// stiffness and escape force (otforce/trap.h) and binds after a light push against the
// anchor. Per sphere: bound or escaped, in-plane angular deviation and elevation.
struct ExperimentTwoSphere {
    bool bound = false;
    bool escaped = false;
    double angle_deviation_deg = 0;
    double elevation_difference_um = 0;
    double time_s = 0;
};

std::vector<ExperimentTwoSphere> run_experiment_two(Condition condition, std::uint64_t seed,
                                                    const OperatorParams& hand);

}  // namespace otf::sim
