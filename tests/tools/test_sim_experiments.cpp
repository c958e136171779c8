// Experiment III's measures (tools/sim/experiments.hpp): a run on the simulated rig is
// measured against the specimen as it is at each sample, not as the scene had it when the
// run began, and the re-trapping after an escape is not contact.
#include <cmath>
#include <vector>

#include "otforce/otforce.h"
#include "sim/experiments.hpp"
// Check's macros clash with the C++ headers above, so it (and the test helpers) come last.
#include <check.h>

#include "otf_scenes.h"

namespace {

using otf::sim::ExperimentOneTrial;
using otf::sim::RigRun;
using otf::sim::WorldSphere;

std::vector<WorldSphere> specimen(const Eigen::Vector3d& obstacle_um) {
    return {{1, false, {-30, 10, 2}, 2.0, 0}, {2, true, {0, 0, 2}, 2.0, 0}, {3, false, obstacle_um, 2.0, 0}};
}

// The path along y = 0 from x = -30 at 1 um per 10 ms sample; it passes through x = -20.
Eigen::Vector3d along(int n) { return {-30.0 + n, 0, 2}; }

}  // namespace

// While the specimen stands still the segments add up to the one trial of otforce/metrics.h:
// contact 0.07 s (x = -23.5 .. -16.5 is within 4 um of the obstacle: samples -23 .. -17),
// penetration 4 um (through its centre).
START_TEST(a_still_specimen_gives_the_whole_path_measures) {
    otf_scene* scene = otf_test_metrics_scene();
    RigRun run(scene, 1);
    std::vector<double> t, xyz;
    for (int n = 0; n <= 25; ++n) {
        run.sample(0.01 * n, along(n), along(n), specimen({-20, 0, 2}));
        t.push_back(0.01 * n);
        for (int i = 0; i < 3; ++i) xyz.push_back(along(n)[i]);
    }
    otf_trial_metrics whole{};
    whole.struct_size = sizeof whole;
    OTF_ASSERT_OK(otf_metrics_trial(&whole, scene, t.data(), xyz.data(), t.size()));
    const ExperimentOneTrial m = run.trap();
    ck_assert_double_eq_tol(m.completion_time_s, whole.completion_time_s, 1e-12);
    ck_assert_double_eq_tol(m.steering_contact_s, whole.steering_contact_s, 1e-12);
    ck_assert_double_eq_tol(m.steering_contact_s, 0.07, 1e-9);
    ck_assert_double_eq_tol(m.steering_max_penetration_um, whole.steering_max_penetration_um, 1e-12);
    ck_assert_double_eq_tol(m.steering_max_penetration_um, 4.0, 1e-9);
    otf_scene_free(scene);
}
END_TEST

// The obstacle has diffused 10 um off the path before the run: the path through where the
// scene first had it touches nothing. Then it comes back onto the path at sample 5 (0.05 s):
// only the samples after that count.
START_TEST(an_obstacle_is_measured_where_it_is) {
    otf_scene* scene = otf_test_metrics_scene();
    RigRun run(scene, 1);
    for (int n = 0; n <= 25; ++n) run.sample(0.01 * n, along(n), along(n), specimen({-20, 10, 2}));
    ExperimentOneTrial m = run.trap();
    ck_assert_double_eq(m.steering_contact_s, 0.0);
    ck_assert_double_eq(m.steering_max_penetration_um, 0.0);
    ck_assert_double_eq_tol(m.completion_time_s, 0.25, 1e-12);

    otf_scene* again = otf_test_metrics_scene();
    RigRun back(again, 1);
    // Moved to (-25, 10) until 0.05 s, then to (-25, 0): the path (x = -30 + n) meets it
    // from x = -28.5 (n = 2) on, but it is on the path only from sample 5 (x = -25).
    for (int n = 0; n <= 25; ++n)
        back.sample(0.01 * n, along(n), along(n), specimen(n < 5 ? Eigen::Vector3d(-25, 10, 2) : Eigen::Vector3d(-25, 0, 2)));
    m = back.trap();
    // Samples 5 .. 8 (x = -25 .. -22; -21.5 is the edge): 0.04 s, 4 um deep at x = -25.
    ck_assert_double_eq_tol(m.steering_contact_s, 0.04, 1e-9);
    ck_assert_double_eq_tol(m.steering_max_penetration_um, 4.0, 1e-9);
    otf_scene_free(scene);
    otf_scene_free(again);
}
END_TEST

// An escape in contact at 0.10 s: the attempt ends one period later, and the re-trapped
// sphere's next sample at 0.15 s is out of contact. The pause is not contact; it is part of
// the completion time.
START_TEST(re_trapping_after_an_escape_is_not_contact) {
    otf_scene* scene = otf_test_metrics_scene();
    RigRun run(scene, 1);
    const Eigen::Vector3d touching(-23, 0, 2), clear(-30, 0, 2);
    for (int n = 0; n <= 10; ++n) run.sample(0.01 * n, n < 10 ? clear : touching, clear, specimen({-20, 0, 2}));
    run.end_attempt(0.101);
    run.sample(0.15, clear, clear, specimen({-20, 0, 2}));
    const ExperimentOneTrial m = run.trap();
    ck_assert_double_eq_tol(m.steering_contact_s, 0.001, 1e-9);
    ck_assert_double_eq_tol(m.steering_max_penetration_um, 1.0, 1e-9);
    ck_assert_double_eq_tol(m.completion_time_s, 0.15, 1e-12);
    otf_scene_free(scene);
}
END_TEST

#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
// The whole experiment, two trials (each is slow under the sanitizers, so not built there).
// The bead is solid, so measured against the specimen as it is it never penetrates anything
// (the world stops it at contact); against the scene the trial began with, it ran 1.7-3.5 um
// into where an obstacle had been.
//
// Seed 1 under V+H+F: a bead pressed against a sphere climbs it (the axial stiffness is a
// quarter of the lateral), and the hand feels the trap's pull on it as an upward push; with
// the stage mid-travel in z the trap follows the hand up and no sphere escapes (with the
// stage at the end of its z travel: 8 escapes, all axial).
START_TEST(the_trap_follows_a_climbing_bead_up) {
    const otf::sim::ExperimentThreeTrial t = otf::sim::run_experiment_three(true, 1, otf::sim::OperatorParams());
    ck_assert_msg(t.bead_max_penetration_um < 1e-6, "the bead went %g um into a sphere", t.bead_max_penetration_um);
    ck_assert_int_eq(t.escapes, 0);
    ck_assert_int_eq(t.placed, 4);
    ck_assert(t.measures.completion_time_s > 0 && std::isfinite(t.measures.steering_max_penetration_um));
}
END_TEST

// Seed 17 under V+H: an escape can leave the bead resting on another sphere, and the
// re-trap focuses on it there: 14 escapes; aimed at a bead on the glass, each re-trap
// failed at once and there were 214.
START_TEST(a_re_trap_focuses_on_the_bead_where_it_lies) {
    const otf::sim::ExperimentThreeTrial t = otf::sim::run_experiment_three(false, 17, otf::sim::OperatorParams());
    ck_assert_msg(t.bead_max_penetration_um < 1e-6, "the bead went %g um into a sphere", t.bead_max_penetration_um);
    ck_assert_int_le(t.escapes, 30);
}
END_TEST
#endif

int main() {
    Suite* suite = suite_create("sim_experiments");
    TCase* tc = tcase_create("rig_run");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, a_still_specimen_gives_the_whole_path_measures);
    tcase_add_test(tc, an_obstacle_is_measured_where_it_is);
    tcase_add_test(tc, re_trapping_after_an_escape_is_not_contact);
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
    // Whole trials test the experiment's physics, which a sanitizer does not change, and
    // take minutes under one; the cases above run the same measuring code there.
    tcase_add_test(tc, the_trap_follows_a_climbing_bead_up);
    tcase_add_test(tc, a_re_trap_focuses_on_the_bead_where_it_lies);
#endif
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
