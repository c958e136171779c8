/* Session benchmark: prints one JSON object with the median cost of
 *   - otf_session_tick (the whole rig tick: the teleop tick, the stage history, device and
 *     binding checks, the event queue), next to otf_teleop_tick on the same scene in the
 *     same run (its baseline: what the session adds is the difference);
 *   - a camera frame through otf_session_detections (stage from the history, tracking on
 *     the coverslip, the scene update and commit) for 20 spheres, next to otf_tracker_update
 *     on the same detections (the tracking alone).
 * usage: bench_session [repeats]   (default 31) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "otforce/otforce.h"

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int compare(const void *a, const void *b) {
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* A failing call ends the benchmark with the library's message. */
#define CHECK(call)                                                                        \
    do {                                                                                   \
        if ((call) != OTF_OK) {                                                            \
            fprintf(stderr, "bench_session: %s: %s\n", #call, otf_last_error());            \
            return 1;                                                                      \
        }                                                                                  \
    } while (0)

static double median(double *t, int n) {
    qsort(t, (size_t)n, sizeof *t, compare);
    return t[n / 2];
}

#define SPHERES 20
#define TICKS 20000

static const double beam[3] = {16, 16, 41.925}, start[3] = {40, 40, 40};

static void detections(otf_sphere *out, const double stage[3]) {
    int k;
    for (k = 0; k < SPHERES; ++k) {
        memset(&out[k], 0, sizeof out[k]);
        out[k].struct_size = sizeof out[k];
        /* the bead at the beam, the rest on a grid around it */
        out[k].x_px = k == 0 ? 80 : (-60 + 7.0 * (k % 5) + stage[0]) / 0.2 + 40;
        out[k].y_px = k == 0 ? 80 : (-60 + 7.0 * (k / 5) + stage[1]) / 0.2 + 40;
        out[k].radius_px = 8.75;
        out[k].kind = k == 3 ? OTF_SPHERE_ANCHOR : OTF_SPHERE_MOBILE;
    }
}

int main(int argc, char **argv) {
    const int repeats = argc > 1 ? atoi(argv[1]) : 31;
    double *times = malloc((size_t)repeats * sizeof *times), session_ns, teleop_ns, frame_us, tracker_us;
    otf_session_options so;
    otf_session *s = NULL;
    otf_sphere found[SPHERES];
    double t = 10.0;
    size_t n = 0;
    int r, k;
    if (times == NULL || repeats < 1) return 1;
    otf_session_options_init(&so, sizeof so);
    memcpy(so.beam_camera_um, beam, sizeof beam);
    so.max_tick_gap_s = 1.0; /* the benchmark's own pauses are no fault */
    so.camera_stale_s = 1e6;
    CHECK(otf_session_new(&s, start, &so));
    detections(found, start);
    for (k = 0; k < 3; ++k)
        CHECK(otf_session_detections(&n, s, found, SPHERES, sizeof found[0], 160, 160, t, NULL));
    {
        const double goal[3] = {-30, -30, 1.925};
        CHECK(otf_session_set_goal(s, 0, goal));
        CHECK(otf_session_engage(s));
    }
    /* The session's tick. */
    for (r = 0; r < repeats; ++r) {
        double t0;
        otf_session_input in;
        otf_session_output out;
        memset(&in, 0, sizeof in);
        in.struct_size = sizeof in;
        out.struct_size = sizeof out;
        t0 = now_s();
        for (k = 0; k < TICKS; ++k) {
            t += 0.001;
            in.time_s = t;
            in.stylus_mm[0] = 5 * sin(0.001 * k);
            in.stage_measured = k % 100 == 0;
            in.stage_measured_um[0] = in.stage_measured_um[1] = in.stage_measured_um[2] = 40;
            otf_session_tick(&out, s, &in);
        }
        times[r] = (now_s() - t0) / TICKS;
    }
    session_ns = 1e9 * median(times, repeats);
    /* The baseline: the teleop tick alone, on the session's own scene and its own clock. */
    {
        double tt = t;
        otf_scene *scene = NULL;
        otf_frames *frames = NULL;
        otf_guidance *g = NULL;
        otf_governor *gov = NULL;
        otf_teleop *tele = NULL;
        const double zero[3] = {0, 0, 0};
        CHECK(otf_session_scene(&scene, s));
        CHECK(otf_frames_new(&frames, NULL));
        CHECK(otf_guidance_new(&g, scene, frames, NULL));
        CHECK(otf_governor_new(&gov, start, NULL));
        CHECK(otf_teleop_new_flat(&tele, g, gov, frames, beam));
        CHECK(otf_teleop_engage(tele, zero, tt));
        for (r = 0; r < repeats; ++r) {
            double t0;
            otf_teleop_input in;
            otf_teleop_output out;
            memset(&in, 0, sizeof in);
            in.struct_size = sizeof in;
            out.struct_size = sizeof out;
            t0 = now_s();
            for (k = 0; k < TICKS; ++k) {
                tt += 0.001;
                in.time_s = tt;
                in.stylus_mm[0] = 5 * sin(0.001 * k);
                otf_teleop_tick(&out, tele, &in);
            }
            times[r] = (now_s() - t0) / TICKS;
        }
        teleop_ns = 1e9 * median(times, repeats);
        otf_teleop_free(tele);
        otf_governor_free(gov);
        otf_guidance_free(g);
        otf_frames_free(frames);
        otf_scene_free(scene);
    }
    /* A frame of 20 detections exposed 100 ms ago, against the tracker alone. */
    for (r = 0; r < repeats; ++r) {
        double t0 = now_s();
        CHECK(otf_session_detections(&n, s, found, SPHERES, sizeof found[0], 160, 160, t - 0.1, NULL));
        times[r] = now_s() - t0;
    }
    frame_us = 1e6 * median(times, repeats);
    {
        otf_tracker *tracker = NULL;
        size_t tracks = 0;
        CHECK(otf_tracker_new(&tracker, NULL));
        for (r = 0; r < repeats; ++r) {
            double t0 = now_s();
            CHECK(otf_tracker_update(&tracks, tracker, found, SPHERES, sizeof found[0], 1, 80, 80));
            times[r] = now_s() - t0;
        }
        tracker_us = 1e6 * median(times, repeats);
        otf_tracker_free(tracker);
    }
    printf("{\"benchmark\": \"session\", \"spheres\": %d, \"session_tick_ns\": %.0f, \"teleop_tick_ns\": %.0f, "
           "\"session_frame_us\": %.1f, \"tracker_update_us\": %.1f}\n",
           SPHERES, session_ns, teleop_ns, frame_us, tracker_us);
    otf_session_free(s);
    free(times);
    return 0;
}
