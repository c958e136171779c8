/* Trial metrics (otforce/metrics.h) on hand-made trials whose answers are worked out by
 * hand in the comments. */
#include <math.h>

#include "otf_scenes.h"

#define DEG (3.14159265358979323846 / 180.0)

static otf_trial_metrics measure(const otf_scene *scene, const double *t, const double *xyz, size_t n) {
    otf_trial_metrics m;
    memset(&m, 0, sizeof m);
    m.struct_size = sizeof m;
    OTF_ASSERT_OK(otf_metrics_trial(&m, scene, t, xyz, n));
    return m;
}

START_TEST(experiment_one_measures) {
    otf_scene *scene = otf_test_metrics_scene();
    const double t[7] = {0, 0.1, 0.2, 0.4, 0.5, 0.6, 0.8};
    const double xyz[21] = {
        -30, 10, 2,                          /* free */
        -20, 3.5, 2,                         /* 0.5 into the obstacle, for 0.1 s */
        -20, 3.0, 2,                         /* 1.0 into it, for 0.2 s */
        -10, 0, 2,                           /* free */
        3.8, 0, 2,                           /* 0.2 into the anchor, on the line, 0.1 s */
        3.9 * cos(10 * DEG), 3.9 * sin(10 * DEG), 2, /* 0.1 in, 10 degrees off, 0.2 s */
        4 * cos(3 * DEG), 4 * sin(3 * DEG), 2        /* touching, not inside: bound at 3 deg */
    };
    const otf_trial_metrics m = measure(scene, t, xyz, 7);
    ck_assert_double_eq_tol(m.completion_time_s, 0.8, 1e-12);
    ck_assert_double_eq_tol(m.steering_contact_s, 0.3, 1e-12);
    ck_assert_double_eq_tol(m.steering_max_penetration_um, 1.0, 1e-12);
    ck_assert_double_eq_tol(m.binding_contact_s, 0.3, 1e-12);
    ck_assert_double_eq_tol(m.binding_max_penetration_um, 0.2, 1e-12);
    ck_assert_double_eq_tol(m.binding_max_angle_deg, 10.0, 1e-9);
    ck_assert_double_eq_tol(m.final_angle_deg, 3.0, 1e-9);
    ck_assert_double_eq_tol(m.final_elevation_um, 0.0, 1e-12);
    ck_assert_int_eq(m.bound, 1);
    otf_scene_free(scene);
}
END_TEST

/* Experiment II: a sphere bound 1 um above the anchor's centre plane, on the line in x-y:
 * in-plane deviation 0, elevation 1 um; one that never arrived is not bound. */
START_TEST(experiment_two_measures) {
    otf_scene *scene = otf_test_metrics_scene();
    const double t[2] = {0, 1};
    const double raised[6] = {10, 0, 2, sqrt(15.0), 0, 3};
    const double lost[6] = {10, 0, 2, 30, -8, 2};
    otf_trial_metrics m = measure(scene, t, raised, 2);
    ck_assert_double_eq_tol(m.final_angle_deg, 0.0, 1e-12);
    ck_assert_double_eq_tol(m.final_elevation_um, 1.0, 1e-12);
    ck_assert_int_eq(m.bound, 1);
    m = measure(scene, t, lost, 2);
    ck_assert_int_eq(m.bound, 0);
    ck_assert_double_eq_tol(m.final_angle_deg, atan2(8, 30) / DEG, 1e-9);
    otf_scene_free(scene);
}
END_TEST

START_TEST(bad_trials_are_refused) {
    otf_scene *scene = otf_test_metrics_scene();
    otf_scene *no_site = otf_test_scene_with_trapped(2.0);
    otf_trial_metrics m;
    const double t[3] = {0, 0.1, 0.1}, xyz[9] = {0, 9, 0, 1, 9, 0, 2, 9, 0};
    const double t_nan[2] = {0, NAN}, xyz_nan[6] = {0, 9, 0, INFINITY, 9, 0};
    m.struct_size = sizeof m;
    OTF_ASSERT_FAILS(otf_metrics_trial(&m, scene, t, xyz, 3), OTF_E_INVALID_ARG, "t_s must increase");
    OTF_ASSERT_FAILS(otf_metrics_trial(&m, scene, t_nan, xyz, 2), OTF_E_INVALID_ARG, "t_s[1]");
    OTF_ASSERT_FAILS(otf_metrics_trial(&m, scene, t, xyz_nan, 2), OTF_E_INVALID_ARG, "trapped_xyz_um[1]");
    OTF_ASSERT_FAILS(otf_metrics_trial(&m, scene, t, xyz, 0), OTF_E_INVALID_ARG, "at least one");
    OTF_ASSERT_FAILS(otf_metrics_trial(&m, no_site, t, xyz, 1), OTF_E_INVALID_ARG, "binding site");
    OTF_ASSERT_FAILS(otf_metrics_trial(&m, NULL, t, xyz, 1), OTF_E_NULL, "scene");
    OTF_ASSERT_FAILS(otf_metrics_trial(&m, scene, NULL, xyz, 1), OTF_E_NULL, "t_s");
    OTF_ASSERT_FAILS(otf_metrics_trial(NULL, scene, t, xyz, 1), OTF_E_NULL, "out");
    m.struct_size = 6;
    OTF_ASSERT_FAILS(otf_metrics_trial(&m, scene, t, xyz, 1), OTF_E_STRUCT_SIZE, "struct_size");
    otf_scene_free(scene);
    otf_scene_free(no_site);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("metrics");
    TCase *tc = tcase_create("metrics");
    tcase_add_test(tc, experiment_one_measures);
    tcase_add_test(tc, experiment_two_measures);
    tcase_add_test(tc, bad_trials_are_refused);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
