/* The teleoperation tick (otforce/teleop.h): the stylus-to-stage mapping, the clutch, and
 * the safety invariants over a million random ticks with random faults. */
#include <math.h>

#include "otf_scenes.h"

typedef struct rig {
    otf_scene *scene;
    otf_guidance *guidance;
    otf_governor *governor;
    otf_teleop *teleop;
} rig;

/* Beam at camera (50, 50, 2); the stage starts at (10, 10, 0), so the sphere sits at
 * (40, 40, 2) on the coverslip. An obstacle and an anchor with a selected site nearby. */
static rig make_rig(void) {
    rig r;
    otf_frames *frames = NULL;
    otf_teleop_options opts;
    const double start[3] = {10, 10, 0};
    const double trapped[3] = {40, 40, 2}, obstacle[3] = {46, 40, 2}, anchor[3] = {40, 47, 2};
    const double angle = -90;
    OTF_ASSERT_OK(otf_scene_new(&r.scene, NULL));
    OTF_ASSERT_OK(otf_scene_add_sphere(r.scene, 1, OTF_ROLE_MOBILE, trapped, 1.75));
    OTF_ASSERT_OK(otf_scene_add_sphere(r.scene, 2, OTF_ROLE_OBSTACLE, obstacle, 2.0));
    OTF_ASSERT_OK(otf_scene_add_sphere(r.scene, 3, OTF_ROLE_ANCHOR, anchor, 1.845));
    OTF_ASSERT_OK(otf_scene_set_trapped(r.scene, 1));
    OTF_ASSERT_OK(otf_scene_set_pattern(r.scene, 3, &angle, 1));
    OTF_ASSERT_OK(otf_scene_select_site(r.scene, 0));
    OTF_ASSERT_OK(otf_scene_commit(r.scene));
    r.guidance = otf_test_guidance(r.scene, NULL);
    OTF_ASSERT_OK(otf_governor_new(&r.governor, start, NULL));
    OTF_ASSERT_OK(otf_frames_new(&frames, NULL));
    OTF_ASSERT_OK(otf_teleop_options_init(&opts, sizeof opts));
    opts.beam_camera_um[0] = 50;
    opts.beam_camera_um[1] = 50;
    opts.beam_camera_um[2] = 2;
    OTF_ASSERT_OK(otf_teleop_new(&r.teleop, r.guidance, r.governor, frames, &opts));
    otf_frames_free(frames);
    return r;
}

static void free_rig(rig *r) {
    otf_teleop_free(r->teleop);
    otf_governor_free(r->governor);
    otf_guidance_free(r->guidance);
    otf_scene_free(r->scene);
}

static otf_teleop_input input_at(double t, double x_mm, double y_mm) {
    otf_teleop_input in;
    memset(&in, 0, sizeof in);
    in.struct_size = sizeof in;
    in.time_s = t;
    in.stylus_mm[0] = x_mm;
    in.stylus_mm[1] = y_mm;
    return in;
}

static otf_teleop_output tick(rig *r, const otf_teleop_input *in) {
    otf_teleop_output out;
    memset(&out, 0, sizeof out);
    out.struct_size = sizeof out;
    OTF_ASSERT_OK(otf_teleop_tick(&out, r->teleop, in));
    return out;
}

/* physics.md section 2: 10 mm of stylus moves the sphere 6 um; the stage moves the other way. The
 * engage re-indexes, so the sphere starts where it was, whatever the stylus position. */
START_TEST(stylus_moves_the_sphere) {
    rig r = make_rig();
    const double origin[3] = {123, -45, 6};
    otf_teleop_output out;
    otf_teleop_input in;
    int k;
    OTF_ASSERT_OK(otf_teleop_engage(r.teleop, origin, 0.0));
    in = input_at(0.0, 123, -45);
    in.stylus_mm[2] = 6;
    out = tick(&r, &in);
    ck_assert_double_eq_tol(out.trapped_um[0], 40, 1e-12);
    ck_assert_double_eq_tol(out.trapped_um[1], 40, 1e-12);
    for (k = 1; k <= 2000; ++k) { /* 10 mm over 2 s: 3 um/s, under v_max */
        in = input_at(k * 0.001, 123 - 10.0 * k / 2000, -45);
        in.stylus_mm[2] = 6;
        out = tick(&r, &in);
    }
    ck_assert_double_eq_tol(out.trapped_um[0], 34, 1e-9);
    ck_assert_double_eq_tol(out.stage_target_um[0], 16, 1e-9);
    ck_assert(out.flags & OTF_TELEOP_ENGAGED);
    ck_assert(!(out.flags & OTF_TELEOP_SPEED_LIMITED));
    free_rig(&r);
}
END_TEST

/* The clutch holds without faulting; a fault zeroes the force in the same tick and lasts
 * until the next engage; a stale device is a fault. */
START_TEST(clutch_fault_and_staleness) {
    rig r = make_rig();
    const double origin[3] = {0, 0, 0};
    otf_teleop_input in = input_at(0.999, 0, 0);
    otf_teleop_output out;
    out = tick(&r, &in); /* never engaged: held */
    ck_assert(out.flags == 0 && out.force_N[0] == 0 && out.stage_target_um[0] == 10);
    OTF_ASSERT_OK(otf_teleop_engage(r.teleop, origin, 0.0));
    in = input_at(1.0, 5, 0);
    out = tick(&r, &in);
    ck_assert(otf_test_norm(out.force_N) > 0);
    in = input_at(1.001, 5, 0);
    in.faults = OTF_TELEOP_FAULT_STAGE;
    out = tick(&r, &in);
    ck_assert(out.flags & OTF_TELEOP_FAULTED);
    ck_assert(otf_test_norm(out.force_N) == 0);
    in = input_at(1.002, 9, 0); /* the fault is gone, but the loop stays faulted */
    out = tick(&r, &in);
    ck_assert(out.flags & OTF_TELEOP_FAULTED);
    OTF_ASSERT_OK(otf_teleop_engage(r.teleop, in.stylus_mm, 1.002));
    in = input_at(1.003, 9, 0);
    in.camera_age_s = 0.6; /* older than camera_stale_s */
    out = tick(&r, &in);
    ck_assert(out.flags & OTF_TELEOP_FAULTED);
    OTF_ASSERT_OK(otf_teleop_engage(r.teleop, in.stylus_mm, 1.003));
    OTF_ASSERT_OK(otf_teleop_disengage(r.teleop));
    in = input_at(1.004, 9, 0);
    out = tick(&r, &in);
    ck_assert(out.flags == 0 && otf_test_norm(out.force_N) == 0);
    free_rig(&r);
}
END_TEST

static double dist3(const double a[3], const double b[3]) {
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/* Over 10^6 ticks with random stylus readings (huge, NaN and Inf among them), random
 * clocks, random device ages and random faults: the force is finite and within 2 N, the
 * stage stays in its travel and below v_max, and a fault zeroes the force in that tick. */
START_TEST(safety_invariants_over_random_ticks) {
    otf_test_rng rng = {41};
    rig r = make_rig();
    const double specials[5] = {NAN, INFINITY, -INFINITY, 1e300, -1e300};
    double previous_stage[3] = {10, 10, 0}, previous_force[3] = {0, 0, 0}, t = 0;
    long k, faulted = 0, moving = 0, limited = 0;
    int was_faulted = 1;
    for (k = 0; k < 1000000; ++k) {
        otf_teleop_input in;
        otf_teleop_output out;
        const uint64_t pick = otf_test_next(&rng);
        double dt = (pick & 1023) == 0 ? otf_test_uniform(&rng, 0.01, 2.0) : 0.001;
        int i, fault;
        if ((pick >> 10 & 255) == 0) dt = -0.01; /* a clock that steps back */
        t += dt;
        in = input_at(t, otf_test_uniform(&rng, -60, 60), otf_test_uniform(&rng, -60, 60));
        in.stylus_mm[2] = otf_test_uniform(&rng, -20, 20);
        for (i = 0; i < 3; ++i) in.stylus_velocity_mm_s[i] = otf_test_uniform(&rng, -300, 300);
        if ((pick >> 18 & 127) == 0) in.stylus_mm[(pick >> 25) % 3] = specials[(pick >> 27) % 5];
        if ((pick >> 30 & 127) == 0) in.stylus_velocity_mm_s[(pick >> 37) % 3] = specials[(pick >> 39) % 5];
        if ((pick >> 42 & 255) == 0) in.faults = (uint32_t)(1 + (pick >> 50) % 7);
        if ((pick >> 53 & 255) == 0) in.stage_age_s = otf_test_uniform(&rng, 0, 1);
        if ((pick >> 61) == 0) in.haptic_age_s = NAN;
        /* A tick more than max_tick_gap_s (0.05 s) after the previous one is a fault too. */
        fault = in.faults != 0 || in.stage_age_s > 0.25 || isnan(in.haptic_age_s) || (k > 0 && dt > 0.05);
        /* The operator re-engages a while after a fault (and sometimes out of the blue). */
        if ((was_faulted && (pick >> 5 & 7) == 0) || (k & 4095) == 0)
            (void)otf_teleop_engage(r.teleop, in.stylus_mm, t);
        memset(&out, 0, sizeof out);
        out.struct_size = sizeof out;
        otf_teleop_tick(&out, r.teleop, &in);
        OTF_REQUIRE(isfinite(otf_test_norm(out.force_N)) && otf_test_norm(out.force_N) <= 2.0 * (1 + 1e-12),
                    "tick %ld: |F| = %g", k, otf_test_norm(out.force_N));
        for (i = 0; i < 3; ++i)
            OTF_REQUIRE(out.stage_target_um[i] >= 0 && out.stage_target_um[i] <= 80, "tick %ld: outside the travel", k);
        OTF_REQUIRE(dist3(out.stage_target_um, previous_stage) <= 33.92 * 0.01 * (1 + 1e-9),
                    "tick %ld: the stage jumped %g um", k, dist3(out.stage_target_um, previous_stage));
        if (fault) {
            OTF_REQUIRE(out.flags & OTF_TELEOP_FAULTED, "tick %ld: a fault was not flagged", k);
            OTF_REQUIRE(otf_test_norm(out.force_N) == 0, "tick %ld: force under a fault", k);
            OTF_REQUIRE(dist3(out.stage_target_um, previous_stage) == 0, "tick %ld: moved under a fault", k);
            ++faulted;
        }
        /* The step limit: however late the tick, the force moves by at most 0.05 N, except
         * down to zero (a fault or the clutch). */
        OTF_REQUIRE(otf_test_norm(out.force_N) == 0 || dist3(out.force_N, previous_force) <= 0.05 * (1 + 1e-9),
                    "tick %ld: the force jumped %g N", k, dist3(out.force_N, previous_force));
        limited += (out.flags & OTF_TELEOP_STEP_LIMITED) != 0;
        moving += dist3(out.stage_target_um, previous_stage) > 0;
        was_faulted = (out.flags & OTF_TELEOP_FAULTED) != 0;
        memcpy(previous_stage, out.stage_target_um, sizeof previous_stage);
        memcpy(previous_force, out.force_N, sizeof previous_force);
    }
    ck_assert_int_gt(faulted, 1000);
    ck_assert_int_gt(moving, 10000); /* the property was tested on a moving stage */
    ck_assert_int_gt(limited, 100); /* and the step limit acted */
    free_rig(&r);
}
END_TEST

START_TEST(bad_teleop_input_is_refused) {
    rig r = make_rig();
    otf_teleop_input in = input_at(0.0, 0, 0);
    otf_teleop_output out;
    const double origin[3] = {0, 0, 0}, nan3[3] = {NAN, 0, 0};
    OTF_ASSERT_OK(otf_teleop_engage(r.teleop, origin, 0.0));
    in.stylus_mm[1] = NAN;
    in.time_s = 0.001;
    out.struct_size = sizeof out;
    out.force_N[0] = 5;
    OTF_ASSERT_FAILS(otf_teleop_tick(&out, r.teleop, &in), OTF_E_INVALID_ARG, "stylus");
    ck_assert(out.force_N[0] == 0 && (out.flags & OTF_TELEOP_FAULTED) && out.stage_target_um[0] == 10);
    OTF_ASSERT_FAILS(otf_teleop_engage(r.teleop, nan3, 0.0), OTF_E_INVALID_ARG, "stylus_mm");
    OTF_ASSERT_FAILS(otf_teleop_tick(&out, r.teleop, NULL), OTF_E_NULL, "in");
    ck_assert(out.force_N[0] == 0);
    OTF_ASSERT_FAILS(otf_teleop_tick(NULL, r.teleop, &in), OTF_E_NULL, "out");
    OTF_ASSERT_FAILS(otf_teleop_tick(&out, NULL, &in), OTF_E_NULL, "teleop");
    OTF_ASSERT_FAILS(otf_teleop_new(NULL, r.guidance, r.governor, NULL, NULL), OTF_E_NULL, "out");
    {
        otf_teleop *t = NULL;
        OTF_ASSERT_FAILS(otf_teleop_new(&t, r.guidance, NULL, NULL, NULL), OTF_E_NULL, "governor");
        ck_assert_ptr_null(t);
    }
    otf_teleop_free(NULL);
    free_rig(&r);
}
END_TEST


/* No default beam position: NULL options, or options that leave beam_camera_um unset, are
 * refused with a message that says what to set (the old default (0, 0, 0) put the sphere
 * below the glass and sent the full force cap to the hand). */
START_TEST(teleop_without_a_beam_is_refused) {
    rig r = make_rig();
    otf_frames *frames = NULL;
    otf_teleop *t = NULL;
    otf_teleop_options opts;
    const double beam[3] = {50, 50, 2}, inf_beam[3] = {50, INFINITY, 2};
    OTF_ASSERT_OK(otf_frames_new(&frames, NULL));
    OTF_ASSERT_FAILS(otf_teleop_new(&t, r.guidance, r.governor, frames, NULL), OTF_E_INVALID_ARG,
                     "beam_camera_um is not set");
    ck_assert_ptr_null(t);
    OTF_ASSERT_OK(otf_teleop_options_init(&opts, sizeof opts));
    ck_assert(isnan(opts.beam_camera_um[0]));
    OTF_ASSERT_FAILS(otf_teleop_new(&t, r.guidance, r.governor, frames, &opts), OTF_E_INVALID_ARG,
                     "beam_camera_um");
    OTF_ASSERT_FAILS(otf_teleop_new_flat(&t, r.guidance, r.governor, frames, NULL), OTF_E_NULL,
                     "beam_camera_um");
    OTF_ASSERT_FAILS(otf_teleop_new_flat(&t, r.guidance, r.governor, frames, inf_beam),
                     OTF_E_INVALID_ARG, "beam_camera_um");
    OTF_ASSERT_OK(otf_teleop_new_flat(&t, r.guidance, r.governor, frames, beam));
    otf_teleop_free(t);
    otf_frames_free(frames);
    free_rig(&r);
}
END_TEST

/* A late tick: the governor's dt cap keeps the stage step, the step limit keeps the force
 * step at 0.05 N, and a tick more than 50 ms late is a fault (zero force until an engage). */
START_TEST(late_ticks_limit_the_force_step) {
    rig r = make_rig();
    const double origin[3] = {0, 0, 0};
    otf_teleop_input in;
    otf_teleop_output out, before;
    double t = 0;
    int k;
    OTF_ASSERT_OK(otf_teleop_engage(r.teleop, origin, 0.0));
    for (k = 1; k <= 800; ++k) { /* ramped in; the fixture pulls the sphere onto its line */
        t = k * 0.001;
        in = input_at(t, 1.0 / 0.6, 5);
        before = tick(&r, &in);
    }
    ck_assert_double_gt(otf_test_norm(before.force_N), 0.1);
    /* In a tick 40 ms late the hand jerks to 300 mm/s: the guidance force jumps by the
     * 1.5 N of drag, the force sent by 0.05 N. */
    t += 0.040;
    in.time_s = t;
    in.stylus_velocity_mm_s[1] = 300;
    out = tick(&r, &in);
    ck_assert(!(out.flags & OTF_TELEOP_FAULTED));
    ck_assert(out.flags & OTF_TELEOP_STEP_LIMITED);
    ck_assert_double_le(dist3(out.force_N, before.force_N), 0.05 * (1 + 1e-12));
    ck_assert_double_le(dist3(out.stage_target_um, before.stage_target_um), 33.92 * 0.01 * (1 + 1e-12));
    /* Back on time, the force follows again at 0.05 N per tick until it has caught up. */
    for (k = 0; k < 200; ++k) {
        t += 0.001;
        in.time_s = t;
        before = out;
        out = tick(&r, &in);
        ck_assert_double_le(dist3(out.force_N, before.force_N), 0.05 * (1 + 1e-12));
    }
    ck_assert(!(out.flags & OTF_TELEOP_STEP_LIMITED));
    /* 60 ms late: a fault, zero force, and it stays zero until the next engage. */
    t += 0.060;
    in.time_s = t;
    out = tick(&r, &in);
    ck_assert(out.flags & OTF_TELEOP_FAULTED);
    ck_assert(otf_test_norm(out.force_N) == 0);
    t += 0.001;
    in.time_s = t;
    out = tick(&r, &in);
    ck_assert(out.flags & OTF_TELEOP_FAULTED);
    OTF_ASSERT_OK(otf_teleop_engage(r.teleop, in.stylus_mm, t));
    t += 0.001;
    in.time_s = t;
    out = tick(&r, &in);
    ck_assert(!(out.flags & OTF_TELEOP_FAULTED));
    free_rig(&r);
}
END_TEST

/* The ownership rule of common.h: the teleop keeps its guidance and governor alive, so
 * freeing them first changes nothing. */
START_TEST(teleop_keeps_its_handles_alive) {
    rig r = make_rig();
    const double origin[3] = {0, 0, 0};
    otf_teleop_input in;
    otf_teleop_output out;
    int k;
    otf_guidance_free(r.guidance);
    otf_governor_free(r.governor);
    otf_scene_free(r.scene);
    r.guidance = NULL;
    r.governor = NULL;
    r.scene = NULL;
    OTF_ASSERT_OK(otf_teleop_engage(r.teleop, origin, 0.0));
    for (k = 1; k <= 600; ++k) {
        in = input_at(k * 0.001, 0, -3);
        out = tick(&r, &in);
    }
    ck_assert(out.flags & OTF_TELEOP_ENGAGED);
    ck_assert_double_gt(otf_test_norm(out.force_N), 0.03);
    free_rig(&r);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("teleop");
    TCase *tc = tcase_create("teleop");
    /* The work is fixed; under a sanitizer on a loaded 2-core machine it takes minutes. */
    tcase_set_timeout(tc, 400);
    tcase_add_test(tc, stylus_moves_the_sphere);
    tcase_add_test(tc, clutch_fault_and_staleness);
    tcase_add_test(tc, safety_invariants_over_random_ticks);
    tcase_add_test(tc, bad_teleop_input_is_refused);
    tcase_add_test(tc, teleop_without_a_beam_is_refused);
    tcase_add_test(tc, late_ticks_limit_the_force_step);
    tcase_add_test(tc, teleop_keeps_its_handles_alive);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
