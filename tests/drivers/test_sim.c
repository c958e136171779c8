/* The simulated rig behind the sim: devices (otforce/sim.h): devices of one world share it
 * (a stage move shifts the camera's picture by the right number of pixels; the force on the
 * haptic device bends the operator's path), exposure times that are monotonic and right,
 * the stage stream's measured positions with their times, events, the one error store,
 * and every bad sim: URI and specimen. Most tests run on a manual clock: the same run for
 * the same seed, faster than real time, and not at the mercy of a loaded machine. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include "otf_test.h"
#include "otforce/drivers.h"
#include "otforce/physics.h"

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* A manual-clock world called name with no spheres and a 128 x 128 px sensor, the beam at
 * camera (10, 10, 5) um and the stage starting at (0, 0, 0). */
/* A manual-clock world whose trap escapes at escape_force_pN (0: the default). */
static otf_sim_world *manual_world_escaping_at(const char *name, double escape_force_pN) {
    otf_sim_world_options o;
    otf_sim_world *world = NULL;
    OTF_ASSERT_OK(otf_sim_world_options_init(&o, sizeof o));
    if (escape_force_pN > 0) o.escape_force_pN = escape_force_pN;
    o.clock = OTF_SIM_CLOCK_MANUAL;
    o.specimen = OTF_SIM_SPECIMEN_EMPTY;
    o.sensor_width_px = o.sensor_height_px = 128;
    o.beam_camera_um[0] = o.beam_camera_um[1] = 10;
    o.beam_camera_um[2] = 5;
    o.stage_start_um[0] = o.stage_start_um[1] = o.stage_start_um[2] = 0;
    OTF_ASSERT_OK(otf_sim_world_new(&world, name, NULL, &o));
    return world;
}

static otf_sim_world *manual_world(const char *name) { return manual_world_escaping_at(name, 0); }

/* The spheres of the next frame (16-bit), detected; returns their count. */
static size_t detect(otf_sphere *found, size_t capacity, otf_camera_frame *info, otf_camera *camera) {
    static uint16_t pixels[128 * 128];
    otf_vision *vision = NULL;
    int32_t width = 0, height = 0;
    size_t count = 0, i;
    OTF_ASSERT_OK(otf_camera_frame_size(&width, &height, camera));
    ck_assert(width * height <= 128 * 128);
    info->struct_size = sizeof *info;
    OTF_ASSERT_OK(otf_camera_grab_frame(pixels, sizeof pixels, OTF_PIXEL_GRAY16, info, camera));
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    OTF_ASSERT_OK(otf_vision_detect(&count, vision, pixels, width, height, (size_t)width * 2, OTF_PIXEL_GRAY16));
    ck_assert_uint_le(count, capacity);
    for (i = 0; i < count; ++i) found[i].struct_size = sizeof found[i];
    if (count > 0) OTF_ASSERT_OK(otf_vision_spheres(found, capacity, vision, sizeof found[0]));
    otf_vision_free(vision);
    return count;
}

/* The stage moves the coverslip under the camera: an anchor at sample (4, 6) um appears at
 * camera (4, 6) + stage, so a move of (3, -2.4) um shifts it by (15, -12) px. */
START_TEST(a_stage_move_shifts_the_picture) {
    otf_sim_world *world = manual_world("shift");
    otf_stage *stage = NULL;
    otf_camera *camera = NULL;
    otf_sphere found[4];
    otf_camera_frame info;
    const double anchor[3] = {4, 6, 1.8}, start[3] = {2, 3, 0}, moved[3] = {5, 0.6, 0};
    double x0, y0;
    OTF_ASSERT_OK(otf_sim_world_add_sphere(world, 1, OTF_SPHERE_ANCHOR, anchor, 1.8));
    OTF_ASSERT_OK(otf_stage_open(&stage, "sim:?world=shift&travel_um=50", NULL));
    OTF_ASSERT_OK(otf_camera_open(&camera, "sim:?world=shift&fps=50&roi=0,0,96,80&snr=60", NULL));
    OTF_ASSERT_OK(otf_stage_move(NULL, 0, NULL, stage, start));
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.1));
    ck_assert_uint_eq(detect(found, 4, &info, camera), 1);
    ck_assert_double_eq_tol(found[0].x_px, (4 + 2) / 0.2, 0.1);
    ck_assert_double_eq_tol(found[0].y_px, (6 + 3) / 0.2, 0.1);
    x0 = found[0].x_px;
    y0 = found[0].y_px;
    OTF_ASSERT_OK(otf_stage_move(NULL, 0, NULL, stage, moved));
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.1));
    ck_assert_uint_eq(detect(found, 4, &info, camera), 1);
    ck_assert_double_eq_tol(found[0].x_px - x0, 15, 0.1);
    ck_assert_double_eq_tol(found[0].y_px - y0, -12, 0.1);
    otf_camera_free(camera);
    otf_stage_free(stage);
    otf_sim_world_free(world);
}
END_TEST

/* Each frame is rendered as the stage held the world at the middle of its exposure: with
 * the stage slewing at 20 um/s, the anchor's image lies where the stage was at the reported
 * time. A time off by 5 ms would put it 0.5 px away. */
START_TEST(exposure_times_are_monotonic_and_right) {
    otf_sim_world *world = manual_world("exposure");
    otf_stage *stage = NULL;
    otf_camera *camera = NULL;
    otf_sphere found[4];
    otf_camera_frame info;
    const double anchor[3] = {2, 8, 1.8}, start[3] = {2, 0, 0}, far[3] = {12, 0, 0};
    double t_move = 0, previous = -1;
    uint64_t last_index = 0;
    int k;
    OTF_ASSERT_OK(otf_sim_world_add_sphere(world, 1, OTF_SPHERE_ANCHOR, anchor, 1.8));
    OTF_ASSERT_OK(otf_stage_open(&stage, "sim:?world=exposure&travel_um=50&slew_um_s=20", NULL));
    OTF_ASSERT_OK(otf_camera_open(&camera, "sim:?world=exposure&fps=40&exposure_s=0.004&roi=0,0,128,100&snr=60", NULL));
    OTF_ASSERT_OK(otf_stage_move(NULL, 0, NULL, stage, start));
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.5));
    OTF_ASSERT_OK(otf_sim_world_time(&t_move, world));
    OTF_ASSERT_OK(otf_stage_move(NULL, 0, NULL, stage, far));
    /* The first grab gives the newest finished frame, exposed before the move. */
    do ck_assert_uint_eq(detect(found, 4, &info, camera), 1);
    while (info.exposure_time_s <= t_move);
    for (k = 0; k < 12; ++k) {
        double expected_x_um;
        if (k > 0) ck_assert_uint_eq(detect(found, 4, &info, camera), 1);
        ck_assert_int_eq(info.timing, OTF_CAMERA_TIMING_EXACT);
        ck_assert_double_eq(info.exposure_s, 0.004);
        ck_assert_double_eq(info.source_time_s, info.exposure_time_s);
        if (previous >= 0) {
            /* Frames 1/40 s apart, none skipped: the grab waited for each. */
            ck_assert_double_eq_tol(info.exposure_time_s - previous, 0.025, 1e-9);
            ck_assert_uint_eq(info.index, last_index + 1);
        }
        ck_assert_uint_eq(info.dropped, 0);
        previous = info.exposure_time_s;
        last_index = info.index;
        ck_assert(info.exposure_time_s > t_move);
        /* The slew phase of the stage model: 20 um/s from 2 um, on the way to 12 um. */
        expected_x_um = 2 + 2 + 20 * (info.exposure_time_s - t_move);
        ck_assert_msg(fabs(found[0].x_px - expected_x_um / 0.2) < 0.1, "frame %d at %.4f s: x %.3f px, expected %.3f",
                      k, info.exposure_time_s, found[0].x_px, expected_x_um / 0.2);
    }
    otf_camera_free(camera);
    otf_stage_free(stage);
    otf_sim_world_free(world);
}
END_TEST

/* On CLOCK_MONOTONIC: frames come at their rate, each stamped between its own exposure and
 * the grab's return, and a caller that falls behind gets the newest frame with the skipped
 * ones counted. */
START_TEST(real_time_frames_are_on_the_monotonic_clock) {
    otf_camera *camera = NULL;
    otf_camera_frame info;
    static uint8_t pixels[64 * 48];
    double previous = 0, first = 0, before;
    int k;
    OTF_ASSERT_OK(otf_camera_open(&camera, "sim:?world=realtime&fps=100&roi=200,200,64,48", NULL));
    info.struct_size = sizeof info;
    for (k = 0; k < 20; ++k) {
        before = now_s();
        OTF_ASSERT_OK(otf_camera_grab_frame(pixels, sizeof pixels, OTF_PIXEL_GRAY8, &info, camera));
        ck_assert(info.exposure_time_s + 0.5 * info.exposure_s <= now_s() + 1e-6); /* finished */
        ck_assert(info.exposure_time_s > before - 0.5);  /* and recent, even on a loaded machine */
        if (k == 0) first = info.exposure_time_s;
        else ck_assert(info.exposure_time_s > previous);
        /* On the camera's 10 ms grid, whatever was dropped. */
        ck_assert_double_eq_tol(fmod(info.exposure_time_s - first + 1e-7, 0.01), 0, 1e-6);
        previous = info.exposure_time_s;
    }
    {
        struct timespec nap = {0, 100000000};
        nanosleep(&nap, NULL);
    }
    before = now_s();
    OTF_ASSERT_OK(otf_camera_grab_frame(pixels, sizeof pixels, OTF_PIXEL_GRAY8, &info, camera));
    ck_assert_uint_ge(info.dropped, 8); /* 100 ms asleep at 100 frames/s */
    /* The newest frame finished when the grab began, not one from before the nap, however
     * long its render took. */
    ck_assert(info.exposure_time_s > before - 0.02);
    otf_camera_free(camera);
}
END_TEST

/* The operator feels the force set on the device: the same world and seed give the same
 * hand, until a force pushes it aside. It presses button 1 once a goal is given. */
static void operator_path(const char *name, const double *force, double *end_mm, int *pressed) {
    otf_sim_world_options o;
    otf_sim_world *world = NULL;
    otf_haptic *haptic = NULL;
    otf_stage *stage = NULL;
    otf_sim_event events[16];
    double p[3], v[3], goal[3];
    int32_t buttons = 0, bead = 0;
    size_t count = 0, i;
    int k;
    char uri[96];
    OTF_ASSERT_OK(otf_sim_world_options_init(&o, sizeof o));
    o.clock = OTF_SIM_CLOCK_MANUAL;
    OTF_ASSERT_OK(otf_sim_world_new(&world, name, NULL, &o)); /* the default specimen */
    snprintf(uri, sizeof uri, "sim:?world=%s", name);
    OTF_ASSERT_OK(otf_stage_open(&stage, uri, NULL));
    OTF_ASSERT_OK(otf_haptic_open(&haptic, uri, NULL));
    OTF_ASSERT_OK(otf_sim_world_trap(&bead, world));
    ck_assert_int_eq(bead, 2); /* the default specimen's sphere under the beam */
    OTF_ASSERT_OK(otf_sim_world_bead(goal, 1, &bead, world));
    goal[0] += 6; /* 6 um to the right: 10 mm of stylus at 0.6 um/mm */
    OTF_ASSERT_OK(otf_sim_world_set_goal(world, goal));
    *pressed = 0;
    for (k = 0; k < 1500; ++k) {
        OTF_ASSERT_OK(otf_sim_world_advance(world, 0.001));
        OTF_ASSERT_OK(otf_haptic_read(p, v, 1, &buttons, haptic));
        *pressed |= buttons & 1;
        OTF_ASSERT_OK(otf_haptic_set_force(NULL, 0, haptic, force));
    }
    for (i = 0; i < 16; ++i) events[i].struct_size = sizeof events[i];
    OTF_ASSERT_OK(otf_sim_world_events(events, 16, &count, NULL, world, sizeof events[0]));
    ck_assert_uint_eq(count, 2);
    ck_assert_int_eq(events[0].kind, OTF_SIM_EVENT_TRAPPED);
    ck_assert_int_eq(events[0].sphere_id, 2);
    ck_assert_int_eq(events[1].kind, OTF_SIM_EVENT_PRESSED);
    ck_assert_msg(events[1].time_s >= 0.2 && events[1].time_s < 0.25, "pressed at %g s", events[1].time_s);
    for (i = 0; i < 3; ++i) end_mm[i] = p[i];
    otf_haptic_free(haptic);
    otf_stage_free(stage);
    otf_sim_world_free(world);
}

START_TEST(the_force_on_the_device_bends_the_operators_path) {
    const double none[3] = {0, 0, 0}, push[3] = {0, 0.4, 0};
    double a[3], b[3], c[3];
    int pressed = 0;
    operator_path("hand-a", none, a, &pressed);
    ck_assert_int_eq(pressed, 1);
    operator_path("hand-b", none, b, &pressed);
    ck_assert_double_eq(a[0], b[0]); /* deterministic on a manual clock */
    ck_assert_double_eq(a[1], b[1]);
    /* It reached for the goal: about 10 mm in x, at 25 mm/s for 1.3 s. */
    ck_assert_msg(a[0] > 7 && a[0] < 13, "the hand is at x %g mm", a[0]);
    operator_path("hand-c", push, c, &pressed);
    /* 0.4 N through the arm's 0.02 N s/mm: 20 mm/s sideways, which the hand, reaching at
     * 25 mm/s at most, can only partly correct. The noise is the same in both runs. */
    ck_assert_msg(c[1] - a[1] > 3, "the push moved the hand %g mm", c[1] - a[1]);
}
END_TEST

/* The operator waits for the screen: no press while it shows a fault, a press once it has
 * shown the devices healthy for 0.2 s; engage=never never presses. */
START_TEST(the_operator_presses_again_after_a_fault) {
    otf_sim_world_options o;
    otf_sim_world *world = NULL;
    otf_haptic *haptic = NULL, *never = NULL;
    otf_sim_event events[8];
    double goal[3] = {10, 30, 1.925}, p[3], v[3];
    int32_t buttons = 0;
    size_t count = 0, i;
    OTF_ASSERT_OK(otf_sim_world_options_init(&o, sizeof o));
    o.clock = OTF_SIM_CLOCK_MANUAL;
    OTF_ASSERT_OK(otf_sim_world_new(&world, "fault", NULL, &o));
    for (i = 0; i < 8; ++i) events[i].struct_size = sizeof events[i];
    OTF_ASSERT_OK(otf_haptic_open(&haptic, "sim:?world=fault", NULL));
    OTF_ASSERT_OK(otf_sim_world_set_goal(world, goal));
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.3));
    OTF_ASSERT_OK(otf_sim_world_events(events, 8, &count, NULL, world, sizeof events[0]));
    ck_assert_uint_eq(count, 1);
    ck_assert_int_eq(events[0].kind, OTF_SIM_EVENT_PRESSED);
    OTF_ASSERT_OK(otf_sim_world_show(world, OTF_SIM_SCREEN_ENGAGED));
    OTF_ASSERT_OK(otf_sim_world_advance(world, 1.0));
    OTF_ASSERT_OK(otf_sim_world_show(world, OTF_SIM_SCREEN_FAULT));
    OTF_ASSERT_OK(otf_sim_world_advance(world, 1.0)); /* the fault lasts: no press */
    OTF_ASSERT_OK(otf_sim_world_show(world, OTF_SIM_SCREEN_FAULT));
    OTF_ASSERT_OK(otf_sim_world_events(events, 8, &count, NULL, world, sizeof events[0]));
    ck_assert_uint_eq(count, 0);
    OTF_ASSERT_OK(otf_sim_world_show(world, 0)); /* healthy, not engaged */
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.15));
    OTF_ASSERT_OK(otf_sim_world_events(events, 8, &count, NULL, world, sizeof events[0]));
    ck_assert_uint_eq(count, 0); /* not yet: 0.2 s */
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.1));
    OTF_ASSERT_OK(otf_haptic_read(p, v, 1, &buttons, haptic));
    ck_assert_int_eq(buttons, 1);
    OTF_ASSERT_OK(otf_sim_world_events(events, 8, &count, NULL, world, sizeof events[0]));
    ck_assert_uint_eq(count, 1);
    ck_assert_int_eq(events[0].kind, OTF_SIM_EVENT_PRESSED);
    otf_haptic_free(haptic);
    OTF_ASSERT_OK(otf_haptic_open(&never, "sim:?world=fault&engage=never", NULL));
    OTF_ASSERT_OK(otf_sim_world_advance(world, 2.0));
    OTF_ASSERT_OK(otf_sim_world_events(events, 8, &count, NULL, world, sizeof events[0]));
    ck_assert_uint_eq(count, 0);
    otf_haptic_free(never);
    otf_sim_world_free(world);
}
END_TEST

/* The stream thread reads the measured position between moves: each reading is where the
 * stage model had the stage at the reading's time, on CLOCK_MONOTONIC. */
START_TEST(the_stream_reports_measured_positions_with_their_times) {
    otf_stage *stage = NULL;
    otf_stage_stream_status s;
    const double start[3] = {10, 10, 10}, target[3] = {60, 10, 10};
    double t_command, before;
    uint64_t first_count;
    int k;
    OTF_ASSERT_OK(otf_stage_open(&stage, "sim:?world=measure&slew_um_s=100&tau_s=0.0001", NULL));
    s.struct_size = sizeof s;
    OTF_ASSERT_OK(otf_stage_stream_status_get(&s, stage));
    ck_assert_int_eq(s.measured, 1); /* read at open */
    ck_assert_int_eq(s.busy, 0);
    ck_assert_double_eq(s.command_age_s, 0);
    OTF_ASSERT_OK(otf_stage_move(NULL, 0, NULL, stage, start));
    {
        struct timespec settle = {0, 400000000};
        nanosleep(&settle, NULL);
    }
    OTF_ASSERT_OK(otf_stage_stream_start(stage));
    t_command = now_s();
    OTF_ASSERT_OK(otf_stage_stream_target(stage, target));
    before = now_s();
    for (k = 0; k < 40; ++k) {
        struct timespec nap = {0, 5000000};
        double expected;
        nanosleep(&nap, NULL);
        OTF_ASSERT_OK(otf_stage_stream_status_get(&s, stage));
        ck_assert_int_eq(s.measured, 1);
        ck_assert(s.measured_time_s <= s.now_s && s.now_s <= now_s());
        ck_assert_double_eq_tol(s.measured_age_s, s.now_s - s.measured_time_s, 1e-12);
        if (s.measured_time_s < before) continue;
        /* 100 um/s from 10 um since the target was given: never ahead of that, and behind
         * it only by the time the stream thread took to send it (a few ms; the slack allows
         * 50 ms of scheduling delay on a loaded machine). */
        expected = fmin(60, 10 + 100 * (s.measured_time_s - t_command)); /* there after 0.5 s */
        ck_assert_msg(s.measured_xyz_um[0] <= expected + 1e-6 && s.measured_xyz_um[0] >= expected - 5.0,
                      "measured %g um at +%g s", s.measured_xyz_um[0], s.measured_time_s - t_command);
        ck_assert_double_eq_tol(s.measured_xyz_um[1], 10, 1e-9);
    }
    first_count = s.measurements;
    /* At most one reading per 5 ms since the stream started (however long a loaded machine
     * made the loop), and some. */
    ck_assert_msg(first_count >= 3 && (double)first_count <= (s.now_s - t_command) / 0.005 + 2,
                  "%llu readings in %g s", (unsigned long long)first_count, s.now_s - t_command);
    ck_assert_double_eq(s.acked_xyz_um[0], 60);
    ck_assert(s.acked_time_s >= t_command && s.acked_time_s <= s.now_s);
    ck_assert_int_eq(s.busy, 0);
    ck_assert_double_eq(s.command_age_s, 0);
    OTF_ASSERT_OK(otf_stage_stream_stop(stage));
    s.struct_size = 12; /* ends inside a field */
    OTF_ASSERT_FAILS(otf_stage_stream_status_get(&s, stage), OTF_E_STRUCT_SIZE, "struct_size");
    OTF_ASSERT_FAILS(otf_stage_stream_status_get(NULL, stage), OTF_E_NULL, "out_status");
    otf_stage_free(stage);
}
END_TEST

/* Trap, release, escape and binding, with the true positions and the event queue. */
START_TEST(the_world_traps_releases_binds_and_lets_escape) {
    otf_sim_world *world = manual_world("events");
    otf_stage *stage = NULL;
    otf_sim_event events[8];
    const double focus[3] = {10, 10, 5}, bead_at[3] = {10, 10, 2}, anchor_at[3] = {6, 10, 1.8};
    double xyz[3], stage_xyz[3] = {0, 0, 3};
    int32_t id = -1, bound_to = -1;
    size_t count = 0, i;
    uint64_t dropped = 1;
    for (i = 0; i < 8; ++i) events[i].struct_size = sizeof events[i];
    OTF_ASSERT_OK(otf_sim_world_add_sphere(world, 7, OTF_SPHERE_MOBILE, focus, 1.75));
    OTF_ASSERT_OK(otf_sim_world_add_sphere(world, 9, OTF_SPHERE_ANCHOR, anchor_at, 1.8));
    OTF_ASSERT_FAILS(otf_sim_world_add_sphere(world, 7, OTF_SPHERE_MOBILE, bead_at, 1), OTF_E_INVALID_ARG, "taken");
    OTF_ASSERT_OK(otf_stage_open(&stage, "sim:?world=events&travel_um=50", NULL));
    OTF_ASSERT_OK(otf_sim_world_bead(xyz, 1, &id, world));
    ck_assert_int_eq(id, 0);
    /* The beam is at sample (10, 10, 5) - stage: on the bead. */
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    ck_assert_int_eq(id, 7);
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.5));
    OTF_ASSERT_OK(otf_sim_world_bead(xyz, 1, &id, world));
    ck_assert_int_eq(id, 7);
    ck_assert_double_eq_tol(xyz[0], 10, 0.2); /* held: thermal motion of ~0.02 um */
    ck_assert_double_eq_tol(xyz[2], 5, 0.5);
    OTF_ASSERT_OK(otf_sim_world_release(world));
    OTF_ASSERT_OK(otf_sim_world_events(events, 8, &count, &dropped, world, sizeof events[0]));
    ck_assert_uint_eq(count, 2);
    ck_assert_uint_eq(dropped, 0);
    ck_assert_int_eq(events[0].kind, OTF_SIM_EVENT_TRAPPED);
    ck_assert_int_eq(events[1].kind, OTF_SIM_EVENT_RELEASED);
    ck_assert_int_eq(events[1].sphere_id, 7);
    /* Binding: trapped again near the anchor's height and pressed against it lightly, the
     * beam 0.2 um past contact (a drag the trap holds: 2 pN of its 3.3 pN). */
    OTF_ASSERT_OK(otf_sim_world_place_sphere(world, 7, bead_at));
    OTF_ASSERT_OK(otf_stage_move(NULL, 0, NULL, stage, stage_xyz)); /* the focus 2 um up */
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.1));
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    ck_assert_int_eq(id, 7);
    stage_xyz[0] = 0.65; /* contact at bead x 9.55; the beam at 9.35 */
    OTF_ASSERT_OK(otf_stage_move(NULL, 0, NULL, stage, stage_xyz));
    OTF_ASSERT_OK(otf_sim_world_advance(world, 1.0));
    OTF_ASSERT_OK(otf_sim_world_events(events, 8, &count, NULL, world, sizeof events[0]));
    OTF_ASSERT_OK(otf_sim_world_bead(xyz, 1, &id, world));
    ck_assert_msg(count >= 2, "%zu events, the last %d; bead %d at (%g, %g, %g)", count, events[count - 1].kind, id, xyz[0], xyz[1], xyz[2]);
    ck_assert_int_eq(events[count - 1].kind, OTF_SIM_EVENT_BOUND);
    ck_assert_int_eq(events[count - 1].sphere_id, 7);
    ck_assert_int_eq(events[count - 1].anchor_id, 9);
    OTF_ASSERT_OK(otf_sim_world_sphere(xyz, 1, &bound_to, world, 7));
    ck_assert_int_eq(bound_to, 9);
    ck_assert_double_eq_tol(hypot(xyz[0] - 6, xyz[1] - 10), 3.55, 0.1); /* in contact */
    OTF_ASSERT_FAILS(otf_sim_world_place_sphere(world, 7, bead_at), OTF_E_INVALID_ARG, "fixed");
    OTF_ASSERT_FAILS(otf_sim_world_sphere(xyz, 1, NULL, world, 99), OTF_E_INVALID_ARG, "no sphere 99");
    otf_stage_free(stage);
    otf_sim_world_free(world);
}
END_TEST

START_TEST(a_fast_stage_makes_the_bead_escape) {
    otf_sim_world *world = manual_world("escape");
    otf_stage *stage = NULL;
    otf_sim_event events[4];
    const double bead_at[3] = {10, 10, 5}, far[3] = {40, 0, 0};
    double xyz[3];
    int32_t id = 0;
    size_t count = 0, i;
    for (i = 0; i < 4; ++i) events[i].struct_size = sizeof events[i];
    OTF_ASSERT_OK(otf_sim_world_add_sphere(world, 1, OTF_SPHERE_MOBILE, bead_at, 1.75));
    OTF_ASSERT_OK(otf_stage_open(&stage, "sim:?world=escape&travel_um=50&slew_um_s=300", NULL));
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    ck_assert_int_eq(id, 1);
    /* 300 um/s: three times the escape speed of 3.3 pN over 6 pi eta r. */
    OTF_ASSERT_OK(otf_stage_move(NULL, 0, NULL, stage, far));
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.2));
    OTF_ASSERT_OK(otf_sim_world_events(events, 4, &count, NULL, world, sizeof events[0]));
    ck_assert_uint_eq(count, 2);
    ck_assert_int_eq(events[0].kind, OTF_SIM_EVENT_TRAPPED);
    ck_assert_int_eq(events[1].kind, OTF_SIM_EVENT_ESCAPED);
    ck_assert_int_eq(events[1].sphere_id, 1);
    ck_assert(events[1].time_s > 0 && events[1].time_s < 0.05);
    OTF_ASSERT_OK(otf_sim_world_bead(xyz, 1, &id, world));
    ck_assert_int_eq(id, 0);
    otf_stage_free(stage);
    otf_sim_world_free(world);
}
END_TEST

/* The trapped bead's thermal motion has the statistics of the continuous process at the
 * world's 0.5 ms step: variance k_B T / kappa and corner frequency kappa / (2 pi gamma),
 * gamma wall-corrected at the focus's height (physics.md section 6). 200 000 steps
 * (100 s) give the variance to 1.3 % and f_c (from the lag-1 correlation,
 * rho = exp(-2 pi f_c dt)) to 1 % standard error; the tolerances are 4 %, about 3 SE. The
 * Euler-Maruyama step it replaced gives 6 % more variance and an f_c 6 % high here. */
START_TEST(the_trapped_beads_motion_has_the_exact_variance_and_corner_frequency) {
    otf_sim_world *world = manual_world("thermal");
    const double focus[3] = {10, 10, 5}, dt_s = 0.0005, kT_pN_um = 1.380649e-5 * 293.15;
    const int steps = 200000;
    double xyz[3], eta = 0, gamma0 = 0, faxen = 0, sum = 0, sum2 = 0, lag = 0, previous = 0;
    int32_t id = 0;
    int i;
    OTF_ASSERT_OK(otf_sim_world_add_sphere(world, 1, OTF_SPHERE_MOBILE, focus, 1.75));
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    ck_assert_int_eq(id, 1);
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.1)); /* 25 relaxation times */
    for (i = 0; i < steps; ++i) {
        OTF_ASSERT_OK(otf_sim_world_advance(world, dt_s));
        OTF_ASSERT_OK(otf_sim_world_bead(xyz, 1, &id, world));
        ck_assert_int_eq(id, 1);
        xyz[0] -= focus[0];
        sum += xyz[0];
        sum2 += xyz[0] * xyz[0];
        if (i > 0) lag += xyz[0] * previous;
        previous = xyz[0];
    }
    {
        const double mean = sum / steps, variance = sum2 / steps - mean * mean;
        const double rho = (lag / (steps - 1) - mean * mean) / variance;
        const double corner_hz = -log(rho) / (2 * M_PI * dt_s);
        double expected_hz;
        OTF_ASSERT_OK(otf_physics_water_viscosity(&eta, 20));
        OTF_ASSERT_OK(otf_physics_stokes_drag(&gamma0, 1.75, eta));
        OTF_ASSERT_OK(otf_physics_wall_factor(&faxen, OTF_WALL_PARALLEL, 1.75, focus[2]));
        expected_hz = 10 / (2 * M_PI * gamma0 * faxen);
        ck_assert_msg(fabs(variance / (kT_pN_um / 10) - 1) < 0.04, "variance %g um^2, k_B T / kappa %g", variance,
                      kT_pN_um / 10);
        ck_assert_msg(fabs(corner_hz / expected_hz - 1) < 0.04, "f_c %g Hz, kappa / (2 pi gamma) %g Hz", corner_hz,
                      expected_hz);
    }
    otf_sim_world_free(world);
}
END_TEST

/* The drag method's slope in a world whose trap escapes at escape_force_pN: the stage
 * moves back and forth along x at +10 and -15 um/s, and the bead's mean offset from the
 * beam against the stage speed gives kappa = gamma / slope, gamma wall-corrected at the
 * focus, 5 um up. Each leg's first 50 ms (12 relaxation times) are left out, and the
 * offset is read every 0.5 ms (each world step), so that the stage's lag within a 1 ms
 * command does not bias it. */
static double drag_method_stiffness(const char *name, double escape_force_pN) {
    otf_sim_world *world = manual_world_escaping_at(name, escape_force_pN);
    otf_stage *stage = NULL;
    char uri[64];
    const double focus[3] = {10, 10, 5};
    double at[3] = {0, 0, 0}, xyz[3], moved[3], eta = 0, gamma0 = 0, faxen = 0;
    double sv = 0, so = 0, svv = 0, svo = 0, n = 0;
    int32_t id = 0;
    int leg, i, half;
    snprintf(uri, sizeof uri, "sim:?world=%s&travel_um=50", name);
    OTF_ASSERT_OK(otf_sim_world_add_sphere(world, 1, OTF_SPHERE_MOBILE, focus, 1.75));
    OTF_ASSERT_OK(otf_stage_open(&stage, uri, NULL));
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    ck_assert_int_eq(id, 1);
    for (leg = 0; leg < 100; ++leg) {
        const double v_um_s = leg % 2 == 0 ? 10.0 : -15.0;
        const int steps = (int)(20.0 / fabs(v_um_s) / 0.001);
        for (i = 0; i < steps; ++i) {
            at[0] += v_um_s * 0.001;
            OTF_ASSERT_OK(otf_stage_move(NULL, 0, NULL, stage, at));
            for (half = 0; half < 2; ++half) {
                OTF_ASSERT_OK(otf_sim_world_advance(world, 0.0005));
                if (i < 50) continue;
                OTF_ASSERT_OK(otf_sim_world_bead(xyz, 1, &id, world));
                ck_assert_int_eq(id, 1);
                OTF_ASSERT_OK(otf_sim_world_stage(moved, 1, world));
                {
                    const double offset_um = xyz[0] - (focus[0] - moved[0]);
                    sv += v_um_s, so += offset_um, svv += v_um_s * v_um_s, svo += v_um_s * offset_um, n += 1;
                }
            }
        }
    }
    otf_stage_free(stage);
    otf_sim_world_free(world);
    OTF_ASSERT_OK(otf_physics_water_viscosity(&eta, 20));
    OTF_ASSERT_OK(otf_physics_stokes_drag(&gamma0, 1.75, eta));
    OTF_ASSERT_OK(otf_physics_wall_factor(&faxen, OTF_WALL_PARALLEL, 1.75, focus[2]));
    return gamma0 * faxen * (svv - sv * sv / n) / (svo - sv * so / n);
}

/* The drag method's truth in the simulated world. A well that stays linear (escape at
 * 1000 pN) gives kappa = 10 pN/um: 100 legs give it to about 0.3 %, the tolerance is 1 %.
 * The Gaussian well (physics.md section 6) is softer off its centre: to first order the
 * mean offset at speed v is (gamma v / kappa)(1 + (k_B T (3 kx + ky + kz) + (gamma v)^2) /
 * (2 s_max^2)), so the slope through +10 and -15 um/s reads kappa lower by the factor
 * 1 + c0 + gamma^2 (10^3 + 15^3) / (25 * 2 s_max^2), 0.78 % here; the same seed's noise
 * cancels in the ratio to about 0.05 %, the tolerance is 0.15 %. */
START_TEST(the_drag_method_sees_the_linear_stiffness_softened_by_the_gaussian_well) {
    const double kT_pN_um = 1.380649e-5 * 293.15, s_max_pN = 3.3 * sqrt(exp(1.0));
    const double linear = drag_method_stiffness("drag_linear", 1000), gaussian = drag_method_stiffness("drag_gaussian", 0);
    double eta = 0, gamma0 = 0, faxen = 0, gamma, softening;
    OTF_ASSERT_OK(otf_physics_water_viscosity(&eta, 20));
    OTF_ASSERT_OK(otf_physics_stokes_drag(&gamma0, 1.75, eta));
    OTF_ASSERT_OK(otf_physics_wall_factor(&faxen, OTF_WALL_PARALLEL, 1.75, 5));
    gamma = gamma0 * faxen;
    softening = 1 + (kT_pN_um * (3 * 10 + 10 + 2.5) + gamma * gamma * (1000 + 3375) / 25) / (2 * s_max_pN * s_max_pN);
    ck_assert_msg(fabs(linear / 10 - 1) < 0.01, "linear well: drag-method kappa %g pN/um", linear);
    ck_assert_msg(fabs(gaussian / linear * softening - 1) < 0.0015, "Gaussian well: %g pN/um, linear %g, expected ratio %g",
                  gaussian, linear, 1 / softening);
}
END_TEST

/* A frame is the scene averaged over its exposure, as a camera integrates it: the trapped
 * bead's position seen in 4 ms exposures has the variance of an Ornstein-Uhlenbeck
 * process averaged over them, sigma^2 2 (x - 1 + e^-x) / x^2 with x = 2 pi f_c E (Wong and
 * Halvorsen 2006; physics.md section 6), 0.74 sigma^2 here. A frame of the instant at
 * mid-exposure shows all of sigma^2 (37 % more here). 2000 frames give the variance to
 * about 3.3 %; the tolerance is 10 % (at SNR 2000 vision adds well under 1 %). A sanitizer
 * build, where vision is 30 times slower, takes 500 frames (6.6 %) within 20 %. */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define BLUR_FRAMES 500
#define BLUR_TOLERANCE 0.2
#else
#define BLUR_FRAMES 2000
#define BLUR_TOLERANCE 0.1
#endif
START_TEST(the_camera_averages_the_scene_over_its_exposure) {
    otf_sim_world *world = manual_world("blur");
    otf_camera *camera = NULL;
    otf_vision *vision = NULL;
    otf_camera_frame info;
    static uint16_t pixels[64 * 64];
    const double focus[3] = {10, 10, 5}, exposure_s = 0.004, kT_pN_um = 1.380649e-5 * 293.15;
    const int frames = BLUR_FRAMES;
    double eta = 0, gamma0 = 0, faxen = 0, sum = 0, sum2 = 0;
    int32_t id = 0;
    int i;
    OTF_ASSERT_OK(otf_sim_world_add_sphere(world, 1, OTF_SPHERE_MOBILE, focus, 1.75));
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    ck_assert_int_eq(id, 1);
    OTF_ASSERT_OK(otf_camera_open(&camera, "sim:?world=blur&fps=250&exposure_s=0.004&roi=18,18,64,64&snr=2000", NULL));
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    info.struct_size = sizeof info;
    for (i = 0; i < frames; ++i) {
        otf_sphere found;
        size_t count = 0;
        OTF_ASSERT_OK(otf_camera_grab_frame(pixels, sizeof pixels, OTF_PIXEL_GRAY16, &info, camera));
        OTF_ASSERT_OK(otf_vision_detect(&count, vision, pixels, 64, 64, 64 * 2, OTF_PIXEL_GRAY16));
        ck_assert_uint_eq(count, 1);
        found.struct_size = sizeof found;
        OTF_ASSERT_OK(otf_vision_spheres(&found, 1, vision, sizeof found));
        sum += found.x_px * 0.2;
        sum2 += found.x_px * 0.2 * found.x_px * 0.2;
    }
    {
        const double variance = sum2 / frames - (sum / frames) * (sum / frames);
        double x, averaged;
        OTF_ASSERT_OK(otf_physics_water_viscosity(&eta, 20));
        OTF_ASSERT_OK(otf_physics_stokes_drag(&gamma0, 1.75, eta));
        OTF_ASSERT_OK(otf_physics_wall_factor(&faxen, OTF_WALL_PARALLEL, 1.75, focus[2]));
        x = 10 / (gamma0 * faxen) * exposure_s; /* 2 pi f_c E */
        averaged = kT_pN_um / 10 * 2 * (x - 1 + exp(-x)) / (x * x);
        ck_assert_msg(fabs(variance / averaged - 1) < BLUR_TOLERANCE, "variance %g um^2 in %g s exposures, averaged OU %g, instant %g",
                      variance, exposure_s, averaged, kT_pN_um / 10);
    }
    otf_vision_free(vision);
    otf_camera_free(camera);
    otf_sim_world_free(world);
}
END_TEST

/* A world lives while anything holds it; its name is free again afterwards. */
START_TEST(worlds_are_shared_by_name_and_released) {
    otf_sim_world *world = NULL, *again = NULL;
    otf_stage *stage = NULL, *second = NULL;
    otf_camera *camera = NULL;
    double time_s = 0, xyz[3];
    char name[16];
    OTF_ASSERT_FAILS(otf_sim_world_find(&world, "nobody"), OTF_E_INVALID_ARG, "no world called 'nobody'");
    OTF_ASSERT_OK(otf_stage_open(&stage, "sim:?world=shared", NULL));
    OTF_ASSERT_OK(otf_sim_world_find(&world, "shared")); /* made by the stage, default specimen */
    OTF_ASSERT_OK(otf_sim_world_sphere(xyz, 1, NULL, world, 1));
    ck_assert_double_eq(xyz[0], 30); /* the anchor */
    OTF_ASSERT_OK(otf_sim_world_stage(xyz, 1, world));
    ck_assert_double_eq_tol(xyz[0], 38, 1e-9);
    ck_assert_double_eq_tol(xyz[1], 20, 1e-9);
    OTF_ASSERT_FAILS(otf_sim_world_new(&again, "shared", NULL, NULL), OTF_E_INVALID_ARG, "exists already");
    OTF_ASSERT_FAILS(otf_stage_open(&second, "sim:?world=shared", NULL), OTF_E_INVALID_ARG, "has a stage already");
    OTF_ASSERT_FAILS(otf_sim_world_advance(world, 0.1), OTF_E_INVALID_ARG, "CLOCK_MONOTONIC");
    OTF_ASSERT_OK(otf_sim_world_time(&time_s, world));
    ck_assert_double_eq_tol(time_s, now_s(), 0.01);
    OTF_ASSERT_OK(otf_camera_open(&camera, "sim:?world=shared&roi=0,0,16,16", NULL));
    otf_stage_free(stage);
    otf_sim_world_free(world);
    OTF_ASSERT_OK(otf_sim_world_find(&world, "shared")); /* the camera still holds it */
    otf_sim_world_free(world);
    otf_camera_free(camera);
    OTF_ASSERT_FAILS(otf_sim_world_find(&world, "shared"), OTF_E_INVALID_ARG, "no world");
    OTF_ASSERT_OK(otf_sim_world_new(&world, "shared", NULL, NULL));
    otf_sim_world_free(world);
    otf_sim_world_free(NULL);
    ck_assert_int_eq(otf_sim_world_name(name, sizeof name, "sim:?world=w-1.a_b&fps=3"), 7);
    ck_assert_str_eq(name, "w-1.a_b");
    ck_assert_int_eq(otf_sim_world_name(name, sizeof name, "sim:"), 7);
    ck_assert_str_eq(name, "default");
    ck_assert_int_eq(otf_sim_world_name(name, 4, "sim:"), 7);
    ck_assert_str_eq(name, "def");
    OTF_ASSERT_FAILS(otf_sim_world_name(name, sizeof name, "jena-nv40:///dev/ttyUSB0"), OTF_E_INVALID_ARG,
                     "not a sim: URI");
    OTF_ASSERT_FAILS(otf_sim_world_name(name, sizeof name, "sim:?world=a/b"), OTF_E_INVALID_ARG, "world name");
    OTF_ASSERT_FAILS(otf_sim_world_name(name, sizeof name, "sim:%ZZ"), OTF_E_INVALID_ARG, "two hex digits");
}
END_TEST

/* One store: a driver's failure is what otf_last_error() says, and the drivers' own
 * function says the same; a libotforce failure after it replaces both. */
START_TEST(driver_failures_reach_otf_last_error) {
    otf_stage *stage = NULL;
    otf_trap *trap = NULL;
    otf_trap_options o;
    char copy[256];
    ck_assert_int_eq(otf_stage_open(&stage, "bogus:", NULL), OTF_E_INVALID_ARG);
    ck_assert_ptr_nonnull(strstr(otf_last_error(), "otf_stage_open: device URI 'bogus:': unknown stage scheme"));
    ck_assert_str_eq(otf_drivers_last_error(), otf_last_error());
    ck_assert_int_eq(otf_drivers_last_error_copy(copy, sizeof copy), (int)strlen(otf_last_error()));
    ck_assert_str_eq(copy, otf_last_error());
    OTF_ASSERT_OK(otf_trap_options_init(&o, sizeof o));
    o.radius_um = -1;
    ck_assert_int_ne(otf_trap_new(&trap, &o), OTF_OK);
    ck_assert_ptr_nonnull(strstr(otf_drivers_last_error(), "radius_um"));
    ck_assert_str_eq(otf_drivers_last_error(), otf_last_error());
}
END_TEST

static void write_file(const char *path, const char *text) {
    FILE *f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    fputs(text, f);
    fclose(f);
}

/* Every bad sim: URI, specimen file and argument is refused with a message naming it. */
START_TEST(bad_sim_uris_and_specimens_are_refused) {
    otf_stage *stage = NULL;
    otf_haptic *haptic = NULL;
    otf_camera *camera = NULL;
    otf_sim_world *world = NULL;
    otf_sim_world_options o;
    char path[] = "/tmp/otf-sim-specimen-XXXXXX";
    double t0;
    const double nowhere[3] = {0, 0, 0.5};
    int32_t id;
    close(mkstemp(path));
    OTF_ASSERT_FAILS(otf_stage_open(&stage, "sim:?bogus=1", NULL), OTF_E_INVALID_ARG, "unknown key 'bogus'");
    OTF_ASSERT_FAILS(otf_haptic_open(&haptic, "sim:?bogus=1", NULL), OTF_E_INVALID_ARG, "unknown key 'bogus'");
    OTF_ASSERT_FAILS(otf_camera_open(&camera, "sim:?bogus=1", NULL), OTF_E_INVALID_ARG, "unknown key 'bogus'");
    OTF_ASSERT_FAILS(otf_stage_open(&stage, "sim:%ZZ", NULL), OTF_E_INVALID_ARG, "two hex digits");
    OTF_ASSERT_FAILS(otf_haptic_open(&haptic, "sim:%ZZ", NULL), OTF_E_INVALID_ARG, "two hex digits");
    OTF_ASSERT_FAILS(otf_camera_open(&camera, "sim:%ZZ", NULL), OTF_E_INVALID_ARG, "two hex digits");
    OTF_ASSERT_FAILS(otf_stage_open(&stage, "sim:?travel_um=1e7", NULL), OTF_E_INVALID_ARG, "at most 10000 um");
    OTF_ASSERT_FAILS(otf_stage_open(&stage, "sim:?tau_s=0", NULL), OTF_E_INVALID_ARG, "tau_s must be positive");
    OTF_ASSERT_FAILS(otf_stage_open(&stage, "sim:?world=", NULL), OTF_E_INVALID_ARG, "world name ''");
    OTF_ASSERT_FAILS(otf_stage_open(&stage, "sim:?world=a%20b", NULL), OTF_E_INVALID_ARG, "world name 'a b'");
    OTF_ASSERT_FAILS(otf_camera_open(&camera, "sim:///tmp/scene.json", NULL), OTF_E_INVALID_ARG, "takes no path");
    OTF_ASSERT_FAILS(otf_camera_open(&camera, "sim:?fps=0", NULL), OTF_E_INVALID_ARG, "fps");
    OTF_ASSERT_FAILS(otf_camera_open(&camera, "sim:?fps=100&exposure_s=0.02", NULL), OTF_E_INVALID_ARG,
                     "exposure_s");
    OTF_ASSERT_FAILS(otf_camera_open(&camera, "sim:?roi=1,2,3", NULL), OTF_E_INVALID_ARG, "roi must be X,Y,W,H");
    OTF_ASSERT_FAILS(otf_camera_open(&camera, "sim:?roi=380,0,10,10", NULL), OTF_E_INVALID_ARG, "384 x 384");
    OTF_ASSERT_FAILS(otf_camera_open(&camera, "sim:?roi=0,0,0,10", NULL), OTF_E_INVALID_ARG, "roi");
    OTF_ASSERT_FAILS(otf_camera_open(&camera, "sim:?seed=1.5", NULL), OTF_E_INVALID_ARG, "seed");
    OTF_ASSERT_FAILS(otf_camera_open(&camera, "sim:?snr=-1", NULL), OTF_E_INVALID_ARG, "snr");
    OTF_ASSERT_FAILS(otf_haptic_open(&haptic, "sim:?engage=sometimes", NULL), OTF_E_INVALID_ARG, "auto or never");
    OTF_ASSERT_FAILS(otf_haptic_open(&haptic, "sim:?script=hold&world=w", NULL), OTF_E_INVALID_ARG, "no world");
    OTF_ASSERT_FAILS(otf_haptic_open(&haptic, "sim:?radius_mm=3", NULL), OTF_E_INVALID_ARG, "script=circle");
    OTF_ASSERT_FAILS(otf_haptic_open(&haptic, "sim:?replay=/nonexistent.csv", NULL), OTF_E_INVALID_ARG,
                     "/nonexistent.csv");
    /* An endless input is refused at once, with bounded memory. */
    t0 = now_s();
    OTF_ASSERT_FAILS(otf_haptic_open(&haptic, "sim:?replay=/dev/zero", NULL), OTF_E_INVALID_ARG,
                     "'/dev/zero' is not a regular file");
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", "/dev/zero", NULL), OTF_E_INVALID_ARG, "not a regular file");
    ck_assert(now_s() - t0 < 1.0);
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", "/nonexistent.json", NULL), OTF_E_INVALID_ARG,
                     "/nonexistent.json");
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", "/tmp", NULL), OTF_E_INVALID_ARG, "is a directory");
    write_file(path, "{\"spheres\": [");
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", path, NULL), OTF_E_INVALID_ARG, "not valid JSON");
    write_file(path, "{\"spheres\": [], \"beam\": 1}");
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", path, NULL), OTF_E_INVALID_ARG, "one key");
    write_file(path, "{\"spheres\": [{\"kind\": \"anchor\", \"x_um\": 1, \"y_um\": 2, \"radius_um\": 1, \"r\": 2}]}");
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", path, NULL), OTF_E_INVALID_ARG, "sphere 1: unknown key 'r'");
    write_file(path, "{\"spheres\": [{\"kind\": \"bead\", \"x_um\": 1, \"y_um\": 2, \"radius_um\": 1}]}");
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", path, NULL), OTF_E_INVALID_ARG, "\"anchor\" or \"mobile\"");
    write_file(path, "{\"spheres\": [{\"kind\": \"mobile\", \"x_um\": 1, \"y_um\": 2, \"radius_um\": 1, \"z_um\": 0.5}]}");
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", path, NULL), OTF_E_INVALID_ARG, "the glass is solid");
    write_file(path, "{\"spheres\": [{\"kind\": \"mobile\", \"x_um\": 1, \"y_um\": 2, \"radius_um\": 1, \"id\": 3},"
                     "{\"kind\": \"mobile\", \"x_um\": 9, \"y_um\": 2, \"radius_um\": 1, \"id\": 3}]}");
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", path, NULL), OTF_E_INVALID_ARG, "sphere 2: id 3 is given twice");
    write_file(path, "{\"spheres\": [{\"kind\": \"mobile\", \"x_um\": \"1\", \"y_um\": 2, \"radius_um\": 1}]}");
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", path, NULL), OTF_E_INVALID_ARG, "x_um must be a number");
    write_file(path, "{\"spheres\": [{\"kind\": \"mobile\", \"x_um\": 1e9, \"y_um\": 2, \"radius_um\": 1}]}");
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", path, NULL), OTF_E_INVALID_ARG, "10 000 um");
    write_file(path, "{\"spheres\": [{\"kind\": \"anchor\", \"x_um\": 1, \"y_um\": 2, \"radius_um\": 1.5},"
                     "{\"kind\": \"mobile\", \"x_um\": 9, \"y_um\": 2, \"radius_um\": 1, \"z_um\": 1.1}]}");
    OTF_ASSERT_OK(otf_sim_world_new(&world, "w", path, NULL));
    OTF_ASSERT_FAILS(otf_sim_world_add_sphere(world, 3, OTF_SPHERE_UNKNOWN, nowhere, 1), OTF_E_INVALID_ARG, "kind");
    OTF_ASSERT_FAILS(otf_sim_world_add_sphere(world, 3, OTF_SPHERE_MOBILE, nowhere, 1), OTF_E_INVALID_ARG, "glass");
    OTF_ASSERT_FAILS(otf_sim_world_add_sphere(world, 0, OTF_SPHERE_MOBILE, nowhere, 0.1), OTF_E_INVALID_ARG, "id");
    OTF_ASSERT_FAILS(otf_sim_world_show(world, 4), OTF_E_INVALID_ARG, "otf_sim_screen");
    OTF_ASSERT_FAILS(otf_sim_world_trap(NULL, world), OTF_E_NULL, "out_id");
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    ck_assert_int_eq(id, 0); /* nothing under the default beam */
    otf_sim_world_free(world);
    world = NULL;
    OTF_ASSERT_OK(otf_sim_world_options_init(&o, sizeof o));
    o.clock = 7;
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", NULL, &o), OTF_E_INVALID_ARG, "otf_sim_clock");
    OTF_ASSERT_OK(otf_sim_world_options_init(&o, sizeof o));
    o.pixel_size_um = NAN;
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", NULL, &o), OTF_E_INVALID_ARG, "pixel_size_um");
    OTF_ASSERT_OK(otf_sim_world_options_init(&o, sizeof o));
    o.temperature_c = 150;
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "w", NULL, &o), OTF_E_DOMAIN, "temperature_c");
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "a b", NULL, NULL), OTF_E_INVALID_ARG, "world name");
    OTF_ASSERT_FAILS(otf_sim_world_new(NULL, "w", NULL, NULL), OTF_E_NULL, "out");
    ck_assert_ptr_null(world);
    ck_assert_ptr_null(stage);
    ck_assert_ptr_null(haptic);
    ck_assert_ptr_null(camera);
    unlink(path);
}
END_TEST

/* A replay or specimen file beyond its size limit is refused before it is parsed. */
START_TEST(oversized_inputs_are_refused) {
    char path[] = "/tmp/otf-sim-large-XXXXXX";
    char uri[96];
    otf_haptic *haptic = NULL;
    otf_sim_world *world = NULL;
    const int fd = mkstemp(path);
    ck_assert_int_eq(ftruncate(fd, (16 << 20) + 1), 0);
    close(fd);
    snprintf(uri, sizeof uri, "sim:?replay=%s", path);
    OTF_ASSERT_FAILS(otf_haptic_open(&haptic, uri, NULL), OTF_E_INVALID_ARG, "larger than 16384 KiB");
    OTF_ASSERT_FAILS(otf_sim_world_new(&world, "big", path, NULL), OTF_E_INVALID_ARG, "larger than 1024 KiB");
    ck_assert_int_eq(truncate(path, 100), 0); /* 100 NUL bytes */
    OTF_ASSERT_FAILS(otf_haptic_open(&haptic, uri, NULL), OTF_E_INVALID_ARG, "NUL byte");
    unlink(path);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("sim");
    TCase *tc = tcase_create("sim");
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    tcase_set_timeout(tc, 300); /* the thermal and camera tests are 30 times slower there */
#else
    tcase_set_timeout(tc, 60);
#endif
    tcase_add_test(tc, a_stage_move_shifts_the_picture);
    tcase_add_test(tc, exposure_times_are_monotonic_and_right);
    tcase_add_test(tc, real_time_frames_are_on_the_monotonic_clock);
    tcase_add_test(tc, the_force_on_the_device_bends_the_operators_path);
    tcase_add_test(tc, the_operator_presses_again_after_a_fault);
    tcase_add_test(tc, the_stream_reports_measured_positions_with_their_times);
    tcase_add_test(tc, the_world_traps_releases_binds_and_lets_escape);
    tcase_add_test(tc, a_fast_stage_makes_the_bead_escape);
    tcase_add_test(tc, the_trapped_beads_motion_has_the_exact_variance_and_corner_frequency);
    tcase_add_test(tc, the_drag_method_sees_the_linear_stiffness_softened_by_the_gaussian_well);
    tcase_add_test(tc, the_camera_averages_the_scene_over_its_exposure);
    tcase_add_test(tc, worlds_are_shared_by_name_and_released);
    tcase_add_test(tc, driver_failures_reach_otf_last_error);
    tcase_add_test(tc, bad_sim_uris_and_specimens_are_refused);
    tcase_add_test(tc, oversized_inputs_are_refused);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
