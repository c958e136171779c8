/* The stage speed governor (otforce/governor.h): over random targets, late ticks and
 * targets beyond the travel, the stage never moves faster than v_max or leaves its travel. */
#include <math.h>

#include "otf_test.h"

static double distance3(const double a[3], const double b[3]) {
    const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

START_TEST(never_too_fast_never_outside) {
    otf_test_rng rng = {31};
    otf_governor_options opts;
    otf_governor *gov = NULL;
    const double start[3] = {40, 40, 10};
    double before[3], after[3];
    long k;
    int i;
    OTF_ASSERT_OK(otf_governor_options_init(&opts, sizeof opts));
    OTF_ASSERT_OK(otf_governor_new(&gov, start, &opts));
    memcpy(before, start, sizeof before);
    for (k = 0; k < 1000000; ++k) {
        double target[3], dt = otf_test_uniform(&rng, 0, 0.002);
        uint32_t flags = 0;
        int outside = 0;
        for (i = 0; i < 3; ++i) {
            target[i] = otf_test_uniform(&rng, -100, 180);
            outside = outside || target[i] < 0 || target[i] > 80;
        }
        if (k % 1000 == 0) dt = otf_test_uniform(&rng, 0.01, 10); /* a late tick */
        OTF_REQUIRE(otf_governor_step(after, &flags, gov, target, dt) == OTF_OK, "%s", otf_last_error());
        OTF_REQUIRE(distance3(after, before) <= 33.92 * fmin(dt, 0.01) * (1 + 1e-12) + 1e-12,
                    "moved %g um in %g s", distance3(after, before), dt);
        for (i = 0; i < 3; ++i) OTF_REQUIRE(after[i] >= 0 && after[i] <= 80, "left the travel: %g", after[i]);
        OTF_REQUIRE(((flags & OTF_GOVERNOR_TRAVEL_CLAMPED) != 0) == outside, "travel flag wrong at step %ld", k);
        OTF_REQUIRE(((flags & OTF_GOVERNOR_DT_CLAMPED) != 0) == (dt > 0.01), "dt flag wrong at step %ld", k);
        memcpy(before, after, sizeof before);
    }
    otf_governor_free(gov);
}
END_TEST

START_TEST(reaches_a_near_target_exactly) {
    otf_governor *gov = NULL;
    const double start[3] = {10, 10, 10}, target[3] = {10.01, 10, 10};
    double at[3];
    uint32_t flags;
    OTF_ASSERT_OK(otf_governor_new(&gov, start, NULL));
    OTF_ASSERT_OK(otf_governor_step(at, &flags, gov, target, 0.001));
    ck_assert_double_eq(at[0], 10.01);
    ck_assert_uint_eq(flags, 0);
    /* the default 33.92 um/s (80 % of the paper's 42.4) for 1 ms: 33.92 nm toward a far target */
    {
        const double far[3] = {70, 10, 10};
        OTF_ASSERT_OK(otf_governor_step(at, &flags, gov, far, 0.001));
        ck_assert_double_eq_tol(at[0], 10.01 + 0.03392, 1e-12);
        ck_assert_uint_eq(flags, OTF_GOVERNOR_SPEED_LIMITED);
    }
    otf_governor_free(gov);
}
END_TEST

START_TEST(bad_governor_input_holds_position) {
    otf_governor *gov = NULL;
    otf_governor_options opts;
    const double start[3] = {10, 10, 10}, nan3[3] = {NAN, 0, 0}, outside[3] = {-1, 0, 0};
    double at[3] = {7, 7, 7}, now[3];
    uint32_t flags = 99;
    OTF_ASSERT_OK(otf_governor_options_init(&opts, sizeof opts));
    opts.travel_min_um[1] = 90;
    OTF_ASSERT_FAILS(otf_governor_new(&gov, start, &opts), OTF_E_DOMAIN, "travel_min_um");
    OTF_ASSERT_OK(otf_governor_options_init(&opts, sizeof opts));
    opts.max_speed_um_s = 0;
    OTF_ASSERT_FAILS(otf_governor_new(&gov, start, &opts), OTF_E_DOMAIN, "max_speed_um_s");
    OTF_ASSERT_FAILS(otf_governor_new(&gov, outside, NULL), OTF_E_DOMAIN, "start_um");
    ck_assert_ptr_null(gov);
    OTF_ASSERT_OK(otf_governor_new(&gov, start, NULL));
    OTF_ASSERT_FAILS(otf_governor_step(at, &flags, gov, nan3, 0.001), OTF_E_INVALID_ARG, "target_um");
    OTF_ASSERT_FAILS(otf_governor_step(at, &flags, gov, start, -0.001), OTF_E_DOMAIN, "dt_s");
    OTF_ASSERT_FAILS(otf_governor_step(at, &flags, gov, start, NAN), OTF_E_INVALID_ARG, "dt_s");
    OTF_ASSERT_FAILS(otf_governor_step(NULL, &flags, gov, start, 0.001), OTF_E_NULL, "out_stage_um");
    OTF_ASSERT_FAILS(otf_governor_reset(gov, outside), OTF_E_DOMAIN, "position_um");
    ck_assert(at[0] == 7 && flags == 99);
    OTF_ASSERT_OK(otf_governor_position(now, gov));
    ck_assert(now[0] == 10 && now[1] == 10 && now[2] == 10);
    otf_governor_free(gov);
    otf_governor_free(NULL);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("governor");
    TCase *tc = tcase_create("governor");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, never_too_fast_never_outside);
    tcase_add_test(tc, reaches_a_near_target_exactly);
    tcase_add_test(tc, bad_governor_input_holds_position);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
