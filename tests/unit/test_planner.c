/* The path planner (otforce/planner.h): the paper's Experiment I scene, a scene built to
 * trap the descent, and bad input. */
#include <math.h>

#include "otf_scenes.h"

#define MAX_VERTICES 20000

static double path[3 * MAX_VERTICES];

/* No point of the polyline, sampled every 0.05 um, touches any object. */
static void assert_collision_free(const otf_scene *scene, const double *xyz, uint32_t n, double radius) {
    uint32_t k;
    for (k = 0; k + 1 < n; ++k) {
        const double *a = xyz + 3 * k, *b = xyz + 3 * (k + 1);
        const double length = sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                                   (b[2] - a[2]) * (b[2] - a[2]));
        const int samples = 1 + (int)(length / 0.05);
        int s;
        for (s = 0; s <= samples; ++s) {
            const double t = (double)s / samples;
            const double p[3] = {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
            int32_t ids[8];
            double depth[8], normal[24];
            size_t hits = 0;
            OTF_ASSERT_OK(otf_scene_contacts(ids, depth, normal, 8, &hits, scene, p, radius));
            /* The goal touches its anchor by design; allow a graze of a nanometre. */
            ck_assert_msg(hits == 0 || depth[0] < 1e-3, "vertex %u: touches id %d by %g um", k, ids[0], depth[0]);
        }
    }
}

/* Paper section 8.1, Fig. 9: four mobile spheres at the corners of the coverslip, an anchor
 * at the centre, obstacle spheres between; 4 um spheres. Each is planned to its site. */
START_TEST(experiment_one_scene_is_solved) {
    const double corners[4][2] = {{10, 10}, {90, 10}, {10, 90}, {90, 90}};
    const double angles[4] = {225, 315, 135, 45};
    const double obstacles[8][2] = {{31, 33}, {68, 31}, {33, 69}, {71, 66},
                                    {52, 27}, {26, 48}, {76, 53}, {47, 76}};
    otf_scene *scene = NULL;
    const double anchor[3] = {50, 50, 2};
    int k;
    OTF_ASSERT_OK(otf_scene_new(&scene, NULL));
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 100, OTF_ROLE_ANCHOR, anchor, 2.0));
    for (k = 0; k < 4; ++k) {
        const double c[3] = {corners[k][0], corners[k][1], 2};
        OTF_ASSERT_OK(otf_scene_add_sphere(scene, 1 + k, OTF_ROLE_MOBILE, c, 2.0));
    }
    for (k = 0; k < 8; ++k) {
        const double c[3] = {obstacles[k][0], obstacles[k][1], 2};
        OTF_ASSERT_OK(otf_scene_add_sphere(scene, 10 + k, OTF_ROLE_OBSTACLE, c, 2.0));
    }
    OTF_ASSERT_OK(otf_scene_set_pattern(scene, 100, angles, 4));
    for (k = 0; k < 4; ++k) {
        otf_guidance *g;
        otf_plan_options opts;
        otf_plan_result result;
        const double start[3] = {corners[k][0], corners[k][1], 2};
        double sites[12];
        size_t n;
        OTF_ASSERT_OK(otf_scene_set_trapped(scene, 1 + k));
        OTF_ASSERT_OK(otf_scene_select_site(scene, (size_t)k));
        OTF_ASSERT_OK(otf_scene_commit(scene));
        g = otf_test_guidance(scene, NULL);
        OTF_ASSERT_OK(otf_plan_options_init(&opts, sizeof opts));
        opts.fallback = OTF_PLAN_FALLBACK_NONE; /* the field alone must do it */
        memset(&result, 0, sizeof result);
        result.struct_size = sizeof result;
        OTF_ASSERT_OK(otf_plan_path(path, MAX_VERTICES, &result, g, start, &opts));
        ck_assert_msg(result.outcome == OTF_PLAN_REACHED, "sphere %d: outcome %d at (%g, %g)", k,
                      result.outcome, result.end_um[0], result.end_um[1]);
        OTF_ASSERT_OK(otf_scene_binding_sites(sites, 4, &n, scene));
        ck_assert(sqrt(pow(result.end_um[0] - sites[3 * k], 2) + pow(result.end_um[1] - sites[3 * k + 1], 2)) <= 1.0);
        ck_assert(result.length_um > 50 && result.length_um < 80);
        assert_collision_free(scene, path, result.vertex_count, 2.0);
        otf_guidance_free(g);
        /* Park the sphere at its site for the next one, as the operator would. */
        {
            const double parked[3] = {sites[3 * k], sites[3 * k + 1], 2};
            OTF_ASSERT_OK(otf_scene_move(scene, 1 + k, parked));
        }
    }
    otf_scene_free(scene);
}
END_TEST

/* A cup of obstacles open toward the start, with the goal behind it: the descent runs into
 * the cup and stalls; the A* detour walks around. */
static otf_scene *cup_scene(void) {
    otf_scene *scene = NULL;
    const double trapped[3] = {0, 0, 2}, goal[3] = {45, 0, 2};
    int k;
    OTF_ASSERT_OK(otf_scene_new(&scene, NULL));
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 1, OTF_ROLE_MOBILE, trapped, 2.0));
    OTF_ASSERT_OK(otf_scene_set_trapped(scene, 1));
    for (k = 0; k <= 12; ++k) {
        const double angle = (-100.0 + k * 200.0 / 12) * 3.14159265358979 / 180;
        const double c[3] = {15 + 9 * cos(angle), 9 * sin(angle), 2};
        OTF_ASSERT_OK(otf_scene_add_sphere(scene, 10 + k, OTF_ROLE_OBSTACLE, c, 2.0));
    }
    OTF_ASSERT_OK(otf_scene_set_goal(scene, goal));
    OTF_ASSERT_OK(otf_scene_commit(scene));
    return scene;
}

START_TEST(stall_in_a_local_minimum_is_reported) {
    otf_scene *scene = cup_scene();
    otf_guidance *g = otf_test_guidance(scene, NULL);
    otf_plan_options opts;
    otf_plan_result result;
    const double start[3] = {0, 0, 2};
    OTF_ASSERT_OK(otf_plan_options_init(&opts, sizeof opts));
    opts.fallback = OTF_PLAN_FALLBACK_NONE;
    result.struct_size = sizeof result;
    OTF_ASSERT_OK(otf_plan_path(path, MAX_VERTICES, &result, g, start, &opts));
    ck_assert_int_eq(result.outcome, OTF_PLAN_STALLED);
    ck_assert_msg(result.end_um[0] > 5 && result.end_um[0] < 24 && fabs(result.end_um[1]) < 1,
                  "stalled at (%g, %g), not in the cup", result.end_um[0], result.end_um[1]);
    assert_collision_free(scene, path, result.vertex_count, 2.0);

    opts.fallback = OTF_PLAN_FALLBACK_ASTAR;
    OTF_ASSERT_OK(otf_plan_path(path, MAX_VERTICES, &result, g, start, &opts));
    ck_assert_int_eq(result.outcome, OTF_PLAN_DETOURED);
    ck_assert_double_eq_tol(result.end_um[0], 45, 1e-9);
    assert_collision_free(scene, path, result.vertex_count, 2.0);
    otf_guidance_free(g);
    otf_scene_free(scene);
}
END_TEST

START_TEST(bad_planner_input_is_refused) {
    otf_scene *scene = otf_test_scene_with_trapped(2.0);
    otf_guidance *g = otf_test_guidance(scene, NULL);
    otf_plan_options opts;
    otf_plan_result result;
    const double start[3] = {0, 0, 2}, goal[3] = {20, 0, 2}, nan3[3] = {NAN, 0, 0};
    result.struct_size = sizeof result;
    OTF_ASSERT_FAILS(otf_plan_path(path, MAX_VERTICES, &result, g, start, NULL), OTF_E_INVALID_ARG, "no goal");
    OTF_ASSERT_OK(otf_scene_set_goal(scene, goal));
    OTF_ASSERT_OK(otf_scene_commit(scene));
    OTF_ASSERT_FAILS(otf_plan_path(path, 3, &result, g, start, NULL), OTF_E_CAPACITY, "capacity");
    OTF_ASSERT_FAILS(otf_plan_path(path, MAX_VERTICES, &result, g, nan3, NULL), OTF_E_INVALID_ARG, "start_um");
    OTF_ASSERT_FAILS(otf_plan_path(path, MAX_VERTICES, NULL, g, start, NULL), OTF_E_NULL, "out_result");
    OTF_ASSERT_OK(otf_plan_options_init(&opts, sizeof opts));
    opts.min_step_um = 1.0;
    OTF_ASSERT_FAILS(otf_plan_path(path, MAX_VERTICES, &result, g, start, &opts), OTF_E_DOMAIN, "min_step_um");
    OTF_ASSERT_OK(otf_plan_options_init(&opts, sizeof opts));
    opts.fallback = 7;
    OTF_ASSERT_FAILS(otf_plan_path(path, MAX_VERTICES, &result, g, start, &opts), OTF_E_INVALID_ARG, "fallback");
    OTF_ASSERT_OK(otf_plan_path(path, MAX_VERTICES, &result, g, start, NULL));
    ck_assert_int_eq(result.outcome, OTF_PLAN_REACHED);
    otf_guidance_free(g);
    otf_scene_free(scene);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("planner");
    TCase *tc = tcase_create("planner");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, experiment_one_scene_is_solved);
    tcase_add_test(tc, stall_in_a_local_minimum_is_reported);
    tcase_add_test(tc, bad_planner_input_is_refused);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
