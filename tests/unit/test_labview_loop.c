/* The worked haptic-loop example of bindings/labview/README.md, step by step, with only
 * functions of the LabVIEW-safe subset (bindings/labview/subset.txt): default options as
 * NULL, flat arrays, handles as pointer-sized integers, and the per-handle error copy. */
#include <math.h>

#include "otf_test.h"

START_TEST(haptic_loop_from_the_readme) {
    otf_frames *frames = NULL;
    otf_scene *scene = NULL;
    otf_guidance *guidance = NULL;
    otf_governor *governor = NULL;
    const double anchor[3] = {40, 40, 1.9}, trapped[3] = {55, 30, 1.9}, obstacle[3] = {48, 34, 1.9};
    const double angles[2] = {0.0, 180.0};
    double sites[3 * 4], stage[3] = {55, 30, 1.9}, values[OTF_GUIDANCE_FLAT_COUNT];
    size_t n_sites = 0;
    char buf[512];
    uint32_t flags, gflags, saw = 0, governor_saw = 0;
    double max_step_um = 0, max_force_N = 0;
    int tick;

    /* 1-2: set-up and task */
    OTF_ASSERT_OK(otf_frames_new(&frames, NULL));
    OTF_ASSERT_OK(otf_scene_new(&scene, NULL));
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 1, OTF_ROLE_ANCHOR, anchor, 1.845));
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 2, OTF_ROLE_MOBILE, trapped, 1.75));
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 3, OTF_ROLE_OBSTACLE, obstacle, 1.8));
    OTF_ASSERT_OK(otf_scene_set_trapped(scene, 2));
    OTF_ASSERT_OK(otf_scene_set_pattern(scene, 1, angles, 2));
    OTF_ASSERT_OK(otf_scene_select_site(scene, 0));
    OTF_ASSERT_OK(otf_scene_commit(scene));
    OTF_ASSERT_OK(otf_scene_binding_sites(sites, 4, &n_sites, scene));
    ck_assert_uint_eq(n_sites, 2);

    /* 3: handles for the loop */
    OTF_ASSERT_OK(otf_guidance_new(&guidance, scene, frames, NULL));
    OTF_ASSERT_OK(otf_governor_new(&governor, stage, NULL));
    OTF_ASSERT_OK(otf_guidance_engage(guidance, 0.0));

    /* 4: 1 s of 1 kHz ticks; the hand pushes the stylus at 108 mm/s, past the 56.5 mm/s
     * (33.92 um/s) that the stage may follow. */
    for (tick = 1; tick <= 1000; ++tick) {
        const double t = tick * 1e-3;
        double stylus_mm[3], target[3], before[3], v_mm_s[3] = {-100.0, 40.0, 0.0};
        int i;
        for (i = 0; i < 3; ++i) stylus_mm[i] = stage[i] / 0.6 + v_mm_s[i] * 1e-3;
        OTF_ASSERT_OK(otf_frames_convert(target, 1, frames, OTF_FRAME_HAPTIC_MM, OTF_FRAME_SAMPLE_UM,
                                         stylus_mm, 1));
        for (i = 0; i < 3; ++i) before[i] = stage[i];
        OTF_ASSERT_OK(otf_governor_step(stage, &flags, governor, target, 1e-3));
        governor_saw |= flags;
        max_step_um = fmax(max_step_um, sqrt(pow(stage[0] - before[0], 2) + pow(stage[1] - before[1], 2) +
                                             pow(stage[2] - before[2], 2)));
        OTF_ASSERT_OK(otf_guidance_evaluate_flat(values, OTF_GUIDANCE_FLAT_COUNT, &gflags, guidance,
                                                 stage, v_mm_s, t));
        max_force_N = fmax(max_force_N, sqrt(values[0] * values[0] + values[1] * values[1] +
                                             values[2] * values[2]));
        saw |= gflags;
    }
    /* The governor held the stage to its default 33.92 um/s; the force stayed within the 2 N
     * cap. */
    ck_assert_double_le(max_step_um, 33.92e-3 * (1 + 1e-12));
    ck_assert_double_le(max_force_N, 2.0 + 1e-12);
    ck_assert_double_gt(max_force_N, 0.01);
    ck_assert_uint_eq(governor_saw, OTF_GOVERNOR_SPEED_LIMITED);
    ck_assert_uint_eq(saw & OTF_GUIDANCE_ZEROED, 0);

    /* A bad tick: zero force, and the message read back through the handle's copy. */
    {
        const double bad[3] = {NAN, 0, 0}, v[3] = {0, 0, 0};
        ck_assert_int_eq(otf_guidance_evaluate_flat(values, OTF_GUIDANCE_FLAT_COUNT, &gflags,
                                                    guidance, bad, v, 3.0), OTF_E_INVALID_ARG);
        ck_assert(values[0] == 0 && values[1] == 0 && values[2] == 0 && gflags == OTF_GUIDANCE_ZEROED);
        ck_assert_int_gt(otf_guidance_last_error_copy(buf, sizeof buf, guidance), 0);
        ck_assert_ptr_nonnull(strstr(buf, "trapped_um"));
    }

    /* 5: the camera moves the obstacle and commits; the next tick sees it. */
    {
        const double moved[3] = {stage[0] + 1.0, stage[1], stage[2]}, v[3] = {0, 0, 0};
        OTF_ASSERT_OK(otf_scene_move(scene, 3, moved));
        OTF_ASSERT_OK(otf_scene_commit(scene));
        OTF_ASSERT_OK(otf_guidance_evaluate_flat(values, OTF_GUIDANCE_FLAT_COUNT, &gflags, guidance,
                                                 stage, v, 3.0));
        ck_assert(gflags & OTF_GUIDANCE_CONTACT);
    }

    /* 6: clean-up */
    OTF_ASSERT_OK(otf_guidance_disengage(guidance));
    otf_governor_free(governor);
    otf_guidance_free(guidance);
    otf_scene_free(scene);
    otf_frames_free(frames);
}
END_TEST

/* The teleoperation tick through its flat companion: the same ticks as the struct form on
 * a twin set of handles, bit for bit, and the same safety rule on a bad input. */
START_TEST(teleop_loop_flat_equals_struct) {
    otf_frames *frames = NULL;
    otf_scene *scene = NULL;
    otf_guidance *g[2] = {NULL, NULL};
    otf_governor *gov[2] = {NULL, NULL};
    otf_teleop *tele[2] = {NULL, NULL};
    const double anchor[3] = {20, 20, 1.9}, trapped[3] = {35, 12, 1.9}, start[3] = {40, 40, 40};
    const double angles[2] = {0.0, 180.0}, zero[3] = {0, 0, 0}, beam[3] = {75, 52, 41.9};
    double values[OTF_TELEOP_FLAT_COUNT];
    uint32_t flags, saw = 0;
    char buf[256];
    int k, tick;
    OTF_ASSERT_OK(otf_frames_new(&frames, NULL));
    OTF_ASSERT_OK(otf_scene_new(&scene, NULL));
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 1, OTF_ROLE_ANCHOR, anchor, 1.845));
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 2, OTF_ROLE_MOBILE, trapped, 1.75));
    OTF_ASSERT_OK(otf_scene_set_trapped(scene, 2));
    OTF_ASSERT_OK(otf_scene_set_pattern(scene, 1, angles, 2));
    OTF_ASSERT_OK(otf_scene_select_site(scene, 0));
    OTF_ASSERT_OK(otf_scene_commit(scene));
    for (k = 0; k < 2; ++k) {
        OTF_ASSERT_OK(otf_guidance_new(&g[k], scene, frames, NULL));
        OTF_ASSERT_OK(otf_governor_new(&gov[k], start, NULL));
        /* The flat constructor: the beam position, the other options at their defaults. */
        OTF_ASSERT_OK(otf_teleop_new_flat(&tele[k], g[k], gov[k], frames, beam));
        OTF_ASSERT_OK(otf_teleop_engage(tele[k], zero, 0.0));
    }
    for (tick = 1; tick <= 400; ++tick) {
        otf_teleop_input in;
        otf_teleop_output out;
        const double t = tick * 1e-3;
        /* A stylus circling at 40 mm/s; a stale camera for ticks 200-209. */
        const double stylus[3] = {2.0 * sin(20.0 * t), 2.0 - 2.0 * cos(20.0 * t), 0};
        const double v[3] = {40.0 * cos(20.0 * t), 40.0 * sin(20.0 * t), 0};
        const double camera_age = tick >= 200 && tick < 210 ? 1.0 : 0.0;
        memset(&in, 0, sizeof in);
        in.struct_size = sizeof in;
        in.time_s = t;
        memcpy(in.stylus_mm, stylus, sizeof stylus);
        memcpy(in.stylus_velocity_mm_s, v, sizeof v);
        in.camera_age_s = camera_age;
        out.struct_size = sizeof out;
        OTF_ASSERT_OK(otf_teleop_tick(&out, tele[0], &in));
        OTF_ASSERT_OK(otf_teleop_tick_flat(values, OTF_TELEOP_FLAT_COUNT, &flags, tele[1], 0, t,
                                           stylus, v, 0.0, 0.0, camera_age));
        ck_assert_uint_eq(flags, out.flags);
        ck_assert(memcmp(values + OTF_TELEOP_FLAT_FORCE, out.force_N, sizeof out.force_N) == 0);
        ck_assert(memcmp(values + OTF_TELEOP_FLAT_STAGE_TARGET, out.stage_target_um, 3 * sizeof(double)) == 0);
        ck_assert(memcmp(values + OTF_TELEOP_FLAT_TRAPPED, out.trapped_um, 3 * sizeof(double)) == 0);
        ck_assert(memcmp(values + OTF_TELEOP_FLAT_FIELD, out.field_N, 3 * sizeof(double)) == 0);
        ck_assert(memcmp(values + OTF_TELEOP_FLAT_FIXTURE, out.fixture_N, 3 * sizeof(double)) == 0);
        ck_assert(memcmp(values + OTF_TELEOP_FLAT_DRAG, out.drag_N, 3 * sizeof(double)) == 0);
        saw |= flags;
        if (tick == 215) {   /* the fault latches until the next engage */
            for (k = 0; k < 2; ++k) OTF_ASSERT_OK(otf_teleop_engage(tele[k], stylus, t));
        }
    }
    ck_assert_uint_eq(saw & (OTF_TELEOP_ENGAGED | OTF_TELEOP_FAULTED), OTF_TELEOP_ENGAGED | OTF_TELEOP_FAULTED);
    /* A bad stylus: zero force, the stage held, the message in the handle's copy. */
    {
        const double bad[3] = {NAN, 0, 0};
        double held[3];
        OTF_ASSERT_OK(otf_governor_position(held, gov[1]));
        ck_assert_int_eq(otf_teleop_tick_flat(values, OTF_TELEOP_FLAT_COUNT, &flags, tele[1], 0, 0.401,
                                              bad, zero, 0, 0, 0), OTF_E_INVALID_ARG);
        ck_assert(values[0] == 0 && values[1] == 0 && values[2] == 0);
        ck_assert(flags & OTF_TELEOP_FAULTED);
        ck_assert(memcmp(values + OTF_TELEOP_FLAT_STAGE_TARGET, held, sizeof held) == 0);
        ck_assert_int_gt(otf_teleop_last_error_copy(buf, sizeof buf, tele[1]), 0);
        ck_assert_ptr_nonnull(strstr(buf, "otf_teleop_tick_flat"));
        ck_assert_int_eq(otf_teleop_tick_flat(values, OTF_TELEOP_FLAT_COUNT, &flags, tele[1], 0, 0.5,
                                              NULL, zero, 0, 0, 0), OTF_E_NULL);
        ck_assert(values[0] == 0 && (flags & OTF_TELEOP_FAULTED));
    }
    /* Nowhere safe to write: nothing is written. */
    values[0] = 7.0;
    flags = 99;
    ck_assert_int_eq(otf_teleop_tick_flat(values, OTF_TELEOP_FLAT_COUNT - 1, &flags, tele[1], 0, 0.5,
                                          zero, zero, 0, 0, 0), OTF_E_CAPACITY);
    ck_assert(values[0] == 7.0 && flags == 99);
    ck_assert_int_eq(otf_teleop_tick_flat(values, OTF_TELEOP_FLAT_COUNT, NULL, tele[1], 0, 0.5,
                                          zero, zero, 0, 0, 0), OTF_E_NULL);
    ck_assert_int_eq(otf_teleop_tick_flat(values, OTF_TELEOP_FLAT_COUNT, &flags, NULL, 0, 0.5,
                                          zero, zero, 0, 0, 0), OTF_E_NULL);
    ck_assert(values[0] == 0 && values[OTF_TELEOP_FLAT_STAGE_TARGET] == 0);
    for (k = 0; k < 2; ++k) {
        otf_teleop_free(tele[k]);
        otf_governor_free(gov[k]);
        otf_guidance_free(g[k]);
    }
    otf_scene_free(scene);
    otf_frames_free(frames);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("labview_loop");
    TCase *tc = tcase_create("readme");
    tcase_add_test(tc, haptic_loop_from_the_readme);
    tcase_add_test(tc, teleop_loop_flat_equals_struct);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
