/* A whole rig session to binding, written as a LabVIEW block diagram calls the libraries:
 * only functions of the LabVIEW-safe subset (bindings/labview/subset.txt), scalars and
 * arrays, handles as pointer-sized integers, the flat tick, the flat events and the flat
 * device calls (bindings/labview/README.md, "The rig session" and "The rig's devices").
 *
 * The rig is the drivers' simulated one: the sim: stage, camera, haptic device and detector
 * of one world, through the same driver code a real rig's URIs run. Its trap holds the bead,
 * its camera renders the specimen at 30 frames/s, its operator model holds the stylus. Only
 * what the program cannot see is the test's harness, through otforce/sim.h: the world's
 * manual clock (so the run is the same on a loaded machine), what the simulated operator
 * sees on the screen, and the world's own account of what happened. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include "otf_test.h"
#include "otforce/drivers.h"

#define PX 0.2
#define MAX_PIXELS (384 * 384)

static const double beam[3] = {50.0, 50.0, 41.925};

/* The harness: a manual-clock world called name, the bead trapped. */
static otf_sim_world *make_world(const char *name, uint64_t seed) {
    otf_sim_world *world = NULL;
    otf_sim_world_options o;
    int32_t trapped = 0;
    OTF_ASSERT_OK(otf_sim_world_options_init(&o, sizeof o));
    o.clock = OTF_SIM_CLOCK_MANUAL;
    o.seed = seed;
    o.pixel_size_um = PX;
    memcpy(o.beam_camera_um, beam, sizeof o.beam_camera_um);
    OTF_ASSERT_OK(otf_sim_world_new(&world, name, NULL, &o));
    OTF_ASSERT_OK(otf_sim_world_trap(&trapped, world));
    ck_assert_int_eq(trapped, 2);
    return world;
}

static char *uri(char *buf, size_t n, const char *name, const char *extra) {
    snprintf(buf, n, "sim:?world=%s%s", name, extra);
    return buf;
}

START_TEST(a_session_to_binding_on_the_drivers_simulated_rig) {
    const char *name = "lv-session-bind";
    otf_sim_world *world = make_world(name, 1);
    /* --- the LabVIEW program's wires --- */
    otf_stage *stage = NULL;
    otf_camera *camera = NULL;
    otf_haptic *hand = NULL;
    otf_detector *detector = NULL;
    otf_session *session = NULL;
    otf_scene *scene = NULL;
    char text[256];
    const double nan3[3] = {NAN, NAN, NAN}, zero2[2] = {0, 0}, rd[2] = {0.5, 0.5}; /* sim:'s Rd */
    double travel[6], stage_now[3], sent[3], measured[3], site[3], xyz[3 * 16], radius[16];
    double frame_info[OTF_CAMERA_FRAME_FLAT_COUNT], sample[OTF_DETECTOR_SAMPLE_FLAT_COUNT], volts[8];
    double values[OTF_SESSION_FLAT_COUNT], summary[OTF_SUMMARY_FLAT_COUNT], feedback[OTF_FEEDBACK_FLAT_COUNT];
    double position[3], velocity[3], offset[3] = {0, 0, 0}, time_s[64];
    double max_force, max_damping, max_stiffness, now = 0, next_frame_s, over_s = -1;
    double largest_N = 0, after_N = 0, worst_offset_error_um = 0;
    int32_t width = 0, height = 0, channels = 0, buttons = 0, clamped = 0, anchor_id = 0;
    int32_t ids[16], roles[16], flags16[16], kind[64], device[64], status[64], sphere[64];
    uint32_t flags = 0;
    size_t n = 0, count = 0, i, anchors = 0;
    int engaged = 0, bound = 0, escaped = 0, faults = 0, frames = 0;
    uint16_t *pixels = malloc(MAX_PIXELS * sizeof *pixels);
    ck_assert_ptr_nonnull(pixels);

    /* 1. Set-up (UI thread): the devices by URI, then the session with their geometry. */
    OTF_ASSERT_OK(otf_stage_open(&stage, uri(text, sizeof text, name, ""), NULL));
    OTF_ASSERT_OK(otf_camera_open(&camera, uri(text, sizeof text, name, "&fps=30"), NULL));
    OTF_ASSERT_OK(otf_haptic_open(&hand, uri(text, sizeof text, name, ""), NULL));
    OTF_ASSERT_OK(otf_detector_open(&detector, uri(text, sizeof text, name, ""), NULL));
    OTF_ASSERT_OK(otf_stage_travel(travel, 2, stage));
    OTF_ASSERT_OK(otf_stage_position(stage_now, 1, stage));
    OTF_ASSERT_OK(otf_camera_frame_size(&width, &height, camera));
    ck_assert((size_t)width * (size_t)height <= MAX_PIXELS);
    OTF_ASSERT_OK(otf_haptic_limits(&max_force, &max_damping, &max_stiffness, hand));
    OTF_ASSERT_OK(otf_detector_channel_count(&channels, detector));
    ck_assert_int_eq(channels, 2);
    /* v_max: the library's default, 80 % of the paper's 42.4 um/s (physics.md section 4). */
    OTF_ASSERT_OK(otf_session_new_flat(&session, stage_now, beam, PX, travel, travel + 3, 33.92, 2.0,
                                       max_damping));

    /* 2. The first frames, until the session knows the spheres; then the task. */
    for (i = 0; i < 3; ++i) {
        OTF_ASSERT_OK(otf_camera_grab_frame_gray16(pixels, MAX_PIXELS, frame_info, OTF_CAMERA_FRAME_FLAT_COUNT,
                                                   camera));
        OTF_ASSERT_OK(otf_session_frame_gray16(&count, session, pixels, (size_t)width * (size_t)height, width,
                                               height, frame_info[OTF_CAMERA_FRAME_FLAT_EXPOSURE_TIME], nan3));
    }
    OTF_ASSERT_OK(otf_session_spheres(ids, roles, xyz, radius, flags16, 16, &n, session));
    for (i = 0; i < n; ++i)
        if (roles[i] == OTF_ROLE_ANCHOR) anchor_id = ids[i], ++anchors;
    ck_assert_uint_eq(anchors, 1);
    {
        const double angles[1] = {180.0}; /* from the left, where the bead starts */
        OTF_ASSERT_OK(otf_session_set_binding(session, 0, anchor_id, angles, 1, 0));
    }
    OTF_ASSERT_OK(otf_session_scene(&scene, session));
    OTF_ASSERT_OK(otf_scene_binding_sites(site, 1, &n, scene));
    otf_scene_free(scene);
    OTF_ASSERT_OK(otf_sim_world_set_goal(world, site)); /* the harness: what the operator aims for */

    /* 3. The loops, on the world's clock: 1 kHz ticks (stylus in, force out, stage target
     * out, the stage measured, the detector read), a frame whenever the camera has one, the
     * events drained. */
    OTF_ASSERT_OK(otf_sim_world_time(&now, world));
    next_frame_s = now + 1.0 / 30;
    while (now < 8.0 && (over_s < 0 || now < over_s + 0.2)) {
        double bead[3], true_stage[3];
        int32_t bead_id = 0;
        OTF_ASSERT_OK(otf_sim_world_advance(world, 0.001)); /* the harness: time passes */
        OTF_ASSERT_OK(otf_sim_world_time(&now, world));
        OTF_ASSERT_OK(otf_haptic_read(position, velocity, 1, &buttons, hand));
        OTF_ASSERT_OK(otf_stage_position(measured, 1, stage));
        /* The detector: volts, then the bead's offset from the beam through Rd. */
        OTF_ASSERT_OK(otf_detector_read_flat(volts, 8, sample, OTF_DETECTOR_SAMPLE_FLAT_COUNT, detector));
        ck_assert_double_eq(sample[OTF_DETECTOR_SAMPLE_FLAT_CHANNEL_COUNT], 2);
        OTF_ASSERT_OK(otf_detector_offset_um(offset, 2, volts, zero2, rd, 2));
        OTF_ASSERT_OK(otf_session_bead_offset(session, offset, sample[OTF_DETECTOR_SAMPLE_FLAT_TIME]));
        /* The harness checks the detector against the world's truth while the bead is held. */
        OTF_ASSERT_OK(otf_sim_world_bead(bead, 1, &bead_id, world));
        OTF_ASSERT_OK(otf_sim_world_stage(true_stage, 1, world));
        if (bead_id != 0)
            for (i = 0; i < 2; ++i)
                worst_offset_error_um = fmax(worst_offset_error_um,
                                             fabs(offset[i] - (bead[i] - (beam[i] - true_stage[i]))));

        otf_session_tick_flat(values, OTF_SESSION_FLAT_COUNT, &flags, session, buttons, now, position, velocity,
                              0, 0, measured, 0, 1, OTF_OK, OTF_OK, OTF_OK);
        OTF_ASSERT_OK(otf_haptic_set_force(sent, 1, hand, values + OTF_SESSION_FLAT_FORCE));
        OTF_ASSERT_OK(otf_stage_move(sent, 1, &clamped, stage, values + OTF_SESSION_FLAT_STAGE_TARGET));
        ck_assert_int_eq(clamped, 0);
        {
            const double f = sqrt(values[0] * values[0] + values[1] * values[1] + values[2] * values[2]);
            largest_N = fmax(largest_N, f);
            if (over_s >= 0) after_N = fmax(after_N, f);
        }
        /* The harness: what the screen shows the simulated operator. */
        OTF_ASSERT_OK(otf_sim_world_show(world, ((flags & OTF_TELEOP_ENGAGED) ? OTF_SIM_SCREEN_ENGAGED : 0u) |
                                                    ((flags & OTF_TELEOP_FAULTED) ? OTF_SIM_SCREEN_FAULT : 0u)));

        if (now >= next_frame_s) { /* the camera loop */
            OTF_ASSERT_OK(otf_camera_grab_frame_gray16(pixels, MAX_PIXELS, frame_info,
                                                       OTF_CAMERA_FRAME_FLAT_COUNT, camera));
            ck_assert_double_eq(frame_info[OTF_CAMERA_FRAME_FLAT_TIMING], OTF_CAMERA_TIMING_EXACT);
            OTF_ASSERT_OK(otf_session_frame_gray16(&count, session, pixels, (size_t)width * (size_t)height, width,
                                                   height, frame_info[OTF_CAMERA_FRAME_FLAT_EXPOSURE_TIME], nan3));
            next_frame_s = frame_info[OTF_CAMERA_FRAME_FLAT_EXPOSURE_TIME] + 1.0 / 30;
            ++frames;
        }
        OTF_ASSERT_OK(otf_session_events_flat(kind, device, status, sphere, time_s, 64, &n, session));
        for (i = 0; i < n; ++i) {
            engaged += kind[i] == OTF_EVENT_ENGAGED;
            bound += kind[i] == OTF_EVENT_BOUND;
            escaped += kind[i] == OTF_EVENT_ESCAPED;
            faults += kind[i] == OTF_EVENT_FAULT;
        }
        OTF_ASSERT_OK(otf_session_get_summary_flat(summary, OTF_SUMMARY_FLAT_COUNT, session));
        if (over_s < 0 && summary[OTF_SUMMARY_FLAT_OUTCOME] != OTF_OUTCOME_RUNNING) over_s = now;
    }

    /* 4. The outcome: the session's view, then the world's. */
    OTF_ASSERT_OK(otf_session_finish(session, OTF_FINISH_TIME_LIMIT));
    OTF_ASSERT_OK(otf_session_get_summary_flat(summary, OTF_SUMMARY_FLAT_COUNT, session));
    OTF_ASSERT_OK(otf_session_get_feedback_flat(feedback, OTF_FEEDBACK_FLAT_COUNT, session));
    ck_assert_double_eq(summary[OTF_SUMMARY_FLAT_OUTCOME], OTF_OUTCOME_BOUND);
    ck_assert_double_eq(summary[OTF_SUMMARY_FLAT_VALID], 1);
    ck_assert_double_eq(summary[OTF_SUMMARY_FLAT_ANCHOR_ID], anchor_id);
    ck_assert_double_eq(summary[OTF_SUMMARY_FLAT_FAULTED_TICKS], 0);
    ck_assert_double_eq(summary[OTF_SUMMARY_FLAT_FRAMES_REFUSED], 0);
    ck_assert_double_gt(feedback[OTF_FEEDBACK_FLAT_BEAD_OFFSETS], 1000);
    ck_assert_int_gt(engaged, 0);
    ck_assert_int_gt(bound, 0);
    ck_assert_int_eq(escaped, 0);
    ck_assert_int_eq(faults, 0);
    ck_assert_double_gt(largest_N, 0);
    ck_assert_double_le(largest_N, 2.0 + 1e-12);
    ck_assert_double_eq(after_N, 0); /* zero force after the outcome */
    /* The detector saw the world's bead: 1 nm of noise (5 sd: 5 nm), and the sample is the
     * world's state at its last 0.5 ms step while the harness reads the stage now, up to
     * 0.5 ms of stage motion at v_max apart (17 nm). Measured: 12 nm at worst. */
    ck_assert_double_lt(worst_offset_error_um, 0.005 + 33.92 * 0.0005);
    ck_assert_int_gt(otf_session_outcome_copy(text, sizeof text, session), 0);
    ck_assert_str_eq(text, "bound");
    {
        otf_sim_event ev[64];
        size_t k;
        int pressed = 0, world_bound = 0, world_escaped = 0;
        OTF_ASSERT_OK(otf_sim_world_events(ev, 64, &n, NULL, world, sizeof ev[0]));
        for (k = 0; k < n; ++k) {
            pressed += ev[k].kind == OTF_SIM_EVENT_PRESSED;
            world_bound += ev[k].kind == OTF_SIM_EVENT_BOUND;
            world_escaped += ev[k].kind == OTF_SIM_EVENT_ESCAPED;
        }
        ck_assert(pressed > 0 && world_bound == 1 && world_escaped == 0);
    }
    printf("labview session (sim: devices): bound after %.3f s, %d frames, largest force %.3f N, "
           "detector within %.4f um of the bead\n",
           summary[OTF_SUMMARY_FLAT_OUTCOME_TIME] - summary[OTF_SUMMARY_FLAT_FIRST_ENGAGE], frames, largest_N,
           worst_offset_error_um);

    /* 5. Clean-up, in any order: the world lives while a device holds it. */
    otf_session_free(session);
    otf_sim_world_free(world);
    otf_detector_free(detector);
    otf_haptic_free(hand);
    otf_camera_free(camera);
    otf_stage_free(stage);
    free(pixels);
}
END_TEST

/* The stage stream as a VI runs it: targets stored at once, the status flat. */
START_TEST(the_stream_calls_a_haptic_loop_makes) {
    const char *name = "lv-session-stream";
    otf_sim_world *world = make_world(name, 3);
    otf_stage *stage = NULL;
    char text[128];
    const double target[3] = {40.0, 22.0, 40.0};
    double st[OTF_STAGE_STATUS_FLAT_COUNT + 1];
    uint64_t targets = 0, moves = 0, superseded = 0;
    int k;
    OTF_ASSERT_OK(otf_stage_open(&stage, uri(text, sizeof text, name, ""), NULL));
    OTF_ASSERT_FAILS(otf_stage_stream_target(stage, target), OTF_E_INVALID_ARG, "stream");
    OTF_ASSERT_OK(otf_stage_stream_start(stage));
    OTF_ASSERT_OK(otf_stage_stream_target(stage, target));
    for (k = 0; k < 2000; ++k) { /* at most 2 s of real time for the stream thread */
        OTF_ASSERT_OK(otf_stage_stream_stats(&targets, &moves, &superseded, stage));
        OTF_ASSERT_OK(otf_stage_stream_status_flat(st, OTF_STAGE_STATUS_FLAT_COUNT, stage));
        if (moves >= 1 && st[OTF_STAGE_STATUS_FLAT_BUSY] == 0 && st[OTF_STAGE_STATUS_FLAT_MEASUREMENTS] >= 1) break;
        OTF_ASSERT_OK(otf_sim_world_advance(world, 0.001));
        {
            const struct timespec ms = {0, 1000000};
            nanosleep(&ms, NULL);
        }
    }
    ck_assert_uint_eq(targets, 1);
    ck_assert_uint_eq(moves, 1);
    ck_assert_double_eq(st[OTF_STAGE_STATUS_FLAT_BUSY], 0);
    ck_assert_double_eq(st[OTF_STAGE_STATUS_FLAT_MEASURED], 1);
    for (k = 0; k < 3; ++k) ck_assert_double_eq(st[OTF_STAGE_STATUS_FLAT_ACKED_XYZ + k], target[k]);
    ck_assert_double_ge(st[OTF_STAGE_STATUS_FLAT_NOW], st[OTF_STAGE_STATUS_FLAT_MEASURED_TIME]);
    ck_assert_double_eq_tol(st[OTF_STAGE_STATUS_FLAT_MEASURED_AGE],
                            st[OTF_STAGE_STATUS_FLAT_NOW] - st[OTF_STAGE_STATUS_FLAT_MEASURED_TIME], 1e-12);
    ck_assert_double_ge(st[OTF_STAGE_STATUS_FLAT_MEASUREMENTS], 1);
    /* A short array is refused, names the count it needs, and is left alone. */
    st[0] = -7;
    OTF_ASSERT_FAILS(otf_stage_stream_status_flat(st, OTF_STAGE_STATUS_FLAT_COUNT - 1, stage), OTF_E_CAPACITY,
                     "OTF_STAGE_STATUS_FLAT_COUNT");
    ck_assert_double_eq(st[0], -7);
    ck_assert_int_gt(otf_stage_last_error_copy(text, sizeof text, stage), 0);
    ck_assert_ptr_nonnull(strstr(text, "OTF_STAGE_STATUS_FLAT_COUNT"));
    OTF_ASSERT_FAILS(otf_stage_stream_status_flat(NULL, OTF_STAGE_STATUS_FLAT_COUNT, stage), OTF_E_NULL,
                     "out_values");
    OTF_ASSERT_FAILS(otf_stage_stream_status_flat(st, OTF_STAGE_STATUS_FLAT_COUNT, NULL), OTF_E_NULL, "stage");
    OTF_ASSERT_OK(otf_stage_stream_stop(stage));
    otf_stage_free(stage);
    otf_sim_world_free(world);
}
END_TEST

/* A refused flat grab or read takes nothing from the source: the next call gets it. */
START_TEST(a_refused_flat_call_takes_nothing_from_the_source) {
    char path[128], text[256];
    FILE *f;
    otf_detector *detector = NULL;
    otf_camera *camera = NULL;
    otf_sim_world *world = make_world("lv-session-refused", 5);
    double volts[2], info[OTF_DETECTOR_SAMPLE_FLAT_COUNT], frame_info[OTF_CAMERA_FRAME_FLAT_COUNT];
    int32_t width = 0, height = 0;
    uint16_t *pixels = malloc(MAX_PIXELS * sizeof *pixels);
    uint8_t *pixels8 = malloc(MAX_PIXELS);
    ck_assert(pixels != NULL && pixels8 != NULL);
    snprintf(path, sizeof path, "/tmp/session-lv-trace-%ld.csv", (long)getpid());
    f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    fputs("t_s,x_V,y_V\n0,0.25,-0.5\n0.001,1.5,2.5\n", f);
    fclose(f);
    snprintf(text, sizeof text, "replay:%s?pace=rows", path);
    OTF_ASSERT_OK(otf_detector_open(&detector, text, NULL));
    OTF_ASSERT_FAILS(otf_detector_read_flat(volts, 2, info, OTF_DETECTOR_SAMPLE_FLAT_COUNT - 1, detector),
                     OTF_E_CAPACITY, "OTF_DETECTOR_SAMPLE_FLAT_COUNT");
    OTF_ASSERT_FAILS(otf_detector_read_flat(volts, 1, info, OTF_DETECTOR_SAMPLE_FLAT_COUNT, detector),
                     OTF_E_CAPACITY, "channels");
    OTF_ASSERT_FAILS(otf_detector_read_flat(volts, 2, NULL, OTF_DETECTOR_SAMPLE_FLAT_COUNT, detector), OTF_E_NULL,
                     "out_values");
    OTF_ASSERT_OK(otf_detector_read_flat(volts, 2, info, OTF_DETECTOR_SAMPLE_FLAT_COUNT, detector));
    ck_assert(volts[0] == 0.25 && volts[1] == -0.5); /* the first row, not the second */
    ck_assert_double_eq(info[OTF_DETECTOR_SAMPLE_FLAT_INDEX], 0);
    ck_assert_double_eq(info[OTF_DETECTOR_SAMPLE_FLAT_CHANNEL_COUNT], 2);
    OTF_ASSERT_OK(otf_detector_read_flat(volts, 2, info, OTF_DETECTOR_SAMPLE_FLAT_COUNT, detector));
    ck_assert(volts[0] == 1.5 && volts[1] == 2.5);
    ck_assert_double_eq(info[OTF_DETECTOR_SAMPLE_FLAT_INDEX], 1);
    ck_assert(isfinite(info[OTF_DETECTOR_SAMPLE_FLAT_TIME]));
    OTF_ASSERT_FAILS(otf_detector_read_flat(volts, 2, info, OTF_DETECTOR_SAMPLE_FLAT_COUNT, detector),
                     OTF_E_END_OF_STREAM, "otf_detector_read");
    otf_detector_free(detector);
    remove(path);

    /* The simulated camera on a manual clock: a refused grab lets no world time pass. */
    OTF_ASSERT_OK(otf_camera_open(&camera, "sim:?world=lv-session-refused&fps=30", NULL));
    OTF_ASSERT_OK(otf_camera_frame_size(&width, &height, camera));
    {
        double before = 0, after = 0;
        OTF_ASSERT_OK(otf_sim_world_time(&before, world));
        OTF_ASSERT_FAILS(otf_camera_grab_frame_gray16(pixels, (size_t)width * (size_t)height - 1, frame_info,
                                                      OTF_CAMERA_FRAME_FLAT_COUNT, camera),
                         OTF_E_CAPACITY, "pixel_count");
        OTF_ASSERT_FAILS(otf_camera_grab_frame_gray16(pixels, MAX_PIXELS, frame_info, OTF_CAMERA_FRAME_FLAT_COUNT - 1,
                                                      camera),
                         OTF_E_CAPACITY, "OTF_CAMERA_FRAME_FLAT_COUNT");
        OTF_ASSERT_FAILS(otf_camera_grab_frame_gray8(NULL, MAX_PIXELS, frame_info, OTF_CAMERA_FRAME_FLAT_COUNT, camera),
                         OTF_E_NULL, "out_pixels");
        OTF_ASSERT_OK(otf_sim_world_time(&after, world));
        ck_assert_double_eq(after, before);
        OTF_ASSERT_OK(otf_camera_grab_frame_gray16(pixels, MAX_PIXELS, frame_info, OTF_CAMERA_FRAME_FLAT_COUNT, camera));
        OTF_ASSERT_OK(otf_sim_world_time(&after, world));
        ck_assert_double_gt(after, before); /* the grab waited for its exposure */
        ck_assert_double_le(frame_info[OTF_CAMERA_FRAME_FLAT_EXPOSURE_TIME], after);
        ck_assert_double_eq(frame_info[OTF_CAMERA_FRAME_FLAT_TIMING], OTF_CAMERA_TIMING_EXACT);
        /* 8 bits: the same frame scaled by 1/257 (camera.h), the next exposure. */
        OTF_ASSERT_OK(otf_camera_grab_frame_gray8(pixels8, MAX_PIXELS, frame_info + 0, OTF_CAMERA_FRAME_FLAT_COUNT,
                                                  camera));
        ck_assert_double_gt(frame_info[OTF_CAMERA_FRAME_FLAT_INDEX], 0);
    }
    otf_camera_free(camera);
    otf_sim_world_free(world);
    free(pixels);
    free(pixels8);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("labview_session");
    TCase *tc = tcase_create("session");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, a_session_to_binding_on_the_drivers_simulated_rig);
    tcase_add_test(tc, the_stream_calls_a_haptic_loop_makes);
    tcase_add_test(tc, a_refused_flat_call_takes_nothing_from_the_source);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
