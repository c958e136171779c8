// The paper's two experiments (section 8) run in simulation: a simulated operator at the
// haptic device, with visual feedback only (V: the display shows no force) or with
// haptics (V+H), through the library's guidance, governor and teleoperation tick.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include <Eigen/Core>

#include "otforce/otforce.h"
#include "sim/operator.hpp"
#include "sim/world.hpp"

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

// Experiment III (beyond the paper, issue 19): Experiment I's scene on the simulated rig,
// through the rig session: the bead sits in the trap of otforce/trap.h among solid
// spheres, the camera's detections keep the session's scene, and a detector measures the
// bead's offset from the beam (the truth plus 5 nm of noise). V+H displays the guidance;
// V+H+F adds the measured trap force (OTF_FEEDBACK_BOTH). The six measures are of the
// sphere where the operator commands it (the trap), as Experiment I's, against the specimen
// as it is at each sample (its free spheres diffuse); plus the escapes.
// After an escape the operator traps the sphere again where it lies and goes on, until it
// is placed or 60 s have passed.
struct ExperimentThreeTrial {
    ExperimentOneTrial measures;
    int escapes = 0;  // of all four spheres
    int placed = 0;   // spheres placed at their site (or bound) within 60 s each
    // The bead's own deepest penetration into any sphere, by the same measure: zero on a
    // solid specimen, so a check that the measures are taken against it as it is.
    double bead_max_penetration_um = 0;
};

// One sphere's run on the simulated rig, measured against the specimen as it is at each
// sample. The free spheres diffuse (World: about 3.6 um rms per axis in 60 s near the
// glass), so the scene a run began with would count the trap passing where an obstacle
// was, not where it is. The path is measured in segments over which the specimen stood
// still (World moves its free spheres every 10 ms), each against `scene` moved to the
// specimen and committed. A sample's contact lasts until the next sample
// (otforce/metrics.h), so a segment ends with its last sample repeated at the next one's
// time, which keeps the sums and maxima exact; an attempt that ended in an escape ends at
// end_attempt's time, so the re-trapping that follows is not contact. The completion time
// is from the first sample to the last, re-trapping included. Both the trap (where the
// operator commands the sphere) and the bead are measured.
class RigRun {
public:
    RigRun(otf_scene* scene, std::int32_t trapped_id);

    void sample(double t_s, const Eigen::Vector3d& trap_um, const Eigen::Vector3d& bead_um,
                const std::vector<WorldSphere>& specimen);
    // The attempt is over (the bead escaped): its last sample lasts until until_s.
    void end_attempt(double until_s) { flush(until_s); }

    bool empty() const { return !(first_s_ <= last_s_); }
    ExperimentOneTrial trap() { return measured(trap_); }
    ExperimentOneTrial bead() { return measured(bead_); }

private:
    ExperimentOneTrial measured(const ExperimentOneTrial& body);
    // Measures the open segment against the committed scene; until_s later than its last
    // sample closes it there.
    void flush(double until_s);

    otf_scene* scene_;
    std::int32_t trapped_id_;
    std::vector<std::pair<std::int32_t, Eigen::Vector3d>> known_;  // where the scene has them
    std::vector<double> times_, trap_path_, bead_path_;            // the open segment
    ExperimentOneTrial trap_, bead_;                               // the closed segments
    double first_s_ = NAN, last_s_ = NAN;
};

// trace, if not null, gets one CSV row per engaged tick (experiment_three_trace_header):
// what the operator felt and did and where the trap and the bead were, against the
// specimen as it is; tools/otf-sim/contacts.py reads it contact by contact.
ExperimentThreeTrial run_experiment_three(bool feel_trap, std::uint64_t seed, const OperatorParams& hand,
                                          std::FILE* trace = nullptr);
extern const char* const experiment_three_trace_header;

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
