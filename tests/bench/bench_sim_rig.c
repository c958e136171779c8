/* The simulated rig's camera and stage, measured: one JSON object on stdout.
 *   render_*_ms        the time a grab of the default specimen takes on a manual-clock
 *                      world (the render alone: nothing waits), full frame and 64 x 64 px
 *   realtime_*         frames a caller gets in `seconds` of real time from a 30 frames/s
 *                      camera of the full frame, against the 30 it asks for (the same-run
 *                      baseline), and how many the camera dropped meanwhile
 *   exposure_error_px  where vision finds an anchor against where the stage had it at the
 *                      reported exposure time, with the stage slewing at 42 um/s (rms)
 *   stage_*            the stream thread's readings in real time: their rate, and the
 *                      largest gap between a reading and the stage model at its time
 * usage: bench_sim_rig [--seconds T] (default 5) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "otf_bench.h"
#include "otforce/drivers.h"
#include "otforce/otforce.h"

static void check(int status, const char *what) {
    if (status != OTF_OK) {
        fprintf(stderr, "bench_sim_rig: %s: %s\n", what, otf_last_error());
        exit(1);
    }
}

/* The median and 90th percentile of n grabs of a camera on a manual world. */
static void render_times(const char *roi, int n, double *median, double *p90) {
    static uint16_t pixels[384 * 384];
    char uri[96];
    otf_sim_world_options o;
    otf_sim_world *world = NULL;
    otf_camera *camera = NULL;
    double *t = malloc(sizeof *t * (size_t)n);
    int k;
    check(otf_sim_world_options_init(&o, sizeof o), "options");
    o.clock = OTF_SIM_CLOCK_MANUAL;
    check(otf_sim_world_new(&world, "bench-render", NULL, &o), "world");
    snprintf(uri, sizeof uri, "sim:?world=bench-render%s", roi);
    check(otf_camera_open(&camera, uri, NULL), uri);
    for (k = 0; k < n; ++k) {
        const double start = otf_test_now_s();
        check(otf_camera_grab_frame(pixels, sizeof pixels, OTF_PIXEL_GRAY16, NULL, camera), "grab");
        t[k] = 1e3 * (otf_test_now_s() - start);
    }
    *median = otf_bench_quantile(t, n, 0.5);
    *p90 = otf_bench_quantile(t, n, 0.9);
    free(t);
    otf_camera_free(camera);
    otf_sim_world_free(world);
}

static double exposure_error_px(void) {
    static uint16_t pixels[128 * 100];
    otf_sim_world_options o;
    otf_sim_world *world = NULL;
    otf_stage *stage = NULL;
    otf_camera *camera = NULL;
    otf_vision *vision = NULL;
    otf_camera_frame info;
    otf_sphere found[4];
    const double anchor[3] = {2, 8, 1.8}, start[3] = {2, 0, 0}, far[3] = {20, 0, 0};
    double t_move = 0, sum = 0;
    size_t count = 0;
    int k, n = 0;
    check(otf_sim_world_options_init(&o, sizeof o), "options");
    o.clock = OTF_SIM_CLOCK_MANUAL;
    o.specimen = OTF_SIM_SPECIMEN_EMPTY;
    o.stage_start_um[0] = o.stage_start_um[1] = o.stage_start_um[2] = 0;
    check(otf_sim_world_new(&world, "bench-exposure", NULL, &o), "world");
    check(otf_sim_world_add_sphere(world, 1, OTF_SPHERE_ANCHOR, anchor, 1.8), "anchor");
    check(otf_stage_open(&stage, "sim:?world=bench-exposure&travel_um=50&slew_um_s=42", NULL), "stage");
    check(otf_camera_open(&camera, "sim:?world=bench-exposure&fps=30&roi=0,0,128,100&snr=20", NULL), "camera");
    check(otf_vision_new(&vision, NULL), "vision");
    check(otf_stage_move(NULL, 0, NULL, stage, start), "move");
    check(otf_sim_world_advance(world, 1.0), "advance");
    check(otf_sim_world_time(&t_move, world), "time");
    check(otf_stage_move(NULL, 0, NULL, stage, far), "move");
    info.struct_size = sizeof info;
    /* 18 um at 42 um/s: 0.43 s of slewing, 12 frames at 30 frames/s. */
    for (k = 0; k < 14; ++k) {
        double predicted_px;
        check(otf_camera_grab_frame(pixels, sizeof pixels, OTF_PIXEL_GRAY16, &info, camera), "grab");
        if (info.exposure_time_s <= t_move + 0.01 || info.exposure_time_s > t_move + 0.42) continue;
        check(otf_vision_detect(&count, vision, pixels, 128, 100, 256, OTF_PIXEL_GRAY16), "detect");
        if (count != 1) continue;
        found[0].struct_size = sizeof found[0];
        check(otf_vision_spheres(found, 4, vision, sizeof found[0]), "spheres");
        predicted_px = (2 + 2 + 42 * (info.exposure_time_s - t_move)) / 0.2;
        sum += (found[0].x_px - predicted_px) * (found[0].x_px - predicted_px);
        ++n;
    }
    otf_vision_free(vision);
    otf_camera_free(camera);
    otf_stage_free(stage);
    otf_sim_world_free(world);
    return n > 0 ? sqrt(sum / n) : NAN;
}

int main(int argc, char **argv) {
    double seconds = 5, full_median, full_p90, roi_median, roi_p90, started, worst_um = 0;
    static uint16_t pixels[384 * 384];
    otf_camera *camera = NULL;
    otf_stage *stage = NULL;
    otf_camera_frame info;
    otf_stage_stream_status s;
    const double from[3] = {10, 20, 40}, to[3] = {70, 20, 40};
    int frames = 0, readings = 0;
    uint64_t last_measurements = 0;
    if (argc == 3 && strcmp(argv[1], "--seconds") == 0) seconds = atof(argv[2]);
    else if (argc != 1) {
        fprintf(stderr, "usage: bench_sim_rig [--seconds T]\n");
        return 2;
    }
    if (!(seconds > 0 && seconds <= 600)) {
        fprintf(stderr, "bench_sim_rig: --seconds takes (0, 600]\n");
        return 2;
    }
    render_times("", 5, &full_median, &full_p90);
    render_times("&roi=218,218,64,64", 20, &roi_median, &roi_p90);

    check(otf_camera_open(&camera, "sim:?world=bench-realtime&fps=30", NULL), "camera");
    info.struct_size = sizeof info;
    for (started = otf_test_now_s(); otf_test_now_s() - started < seconds; ++frames)
        check(otf_camera_grab_frame(pixels, sizeof pixels, OTF_PIXEL_GRAY16, &info, camera), "grab");

    /* The stage stream on the real clock: slew at 42 um/s across 60 um. */
    check(otf_stage_open(&stage, "sim:?world=bench-stage&slew_um_s=42", NULL), "stage");
    check(otf_stage_move(NULL, 0, NULL, stage, from), "move");
    {
        struct timespec settle = {1, 0};
        nanosleep(&settle, NULL);
    }
    check(otf_stage_stream_start(stage), "stream");
    {
        const double t0 = otf_test_now_s();
        double end = t0 + (seconds < 1.4 ? seconds : 1.4);
        check(otf_stage_stream_target(stage, to), "target");
        s.struct_size = sizeof s;
        while (otf_test_now_s() < end) {
            struct timespec nap = {0, 1000000};
            nanosleep(&nap, NULL);
            check(otf_stage_stream_status_get(&s, stage), "status");
            if (s.measurements != last_measurements && s.measured_time_s > t0 + 0.01) {
                /* The stage model: 42 um/s from 10 um, from when the thread sent the target,
                 * which is at the latest the acknowledgement. */
                const double lo = 10 + 42 * (s.measured_time_s - s.acked_time_s), hi = 10 + 42 * (s.measured_time_s - t0);
                const double off = s.measured_xyz_um[0] < lo ? lo - s.measured_xyz_um[0]
                                   : s.measured_xyz_um[0] > hi ? s.measured_xyz_um[0] - hi : 0.0;
                if (off > worst_um) worst_um = off;
                ++readings;
            }
            last_measurements = s.measurements;
        }
        check(otf_stage_stream_stop(stage), "stop");
        printf("{\"benchmark\": \"sim_rig\", \"render_full_frame_384px_median_ms\": %.2f, \"render_full_frame_384px_p90_ms\": %.2f, "
               "\"render_roi_64px_median_ms\": %.2f, \"render_roi_64px_p90_ms\": %.2f, \"realtime_seconds\": %.2f, "
               "\"realtime_requested_fps\": 30, \"realtime_frames_per_s\": %.2f, \"realtime_dropped\": %llu, "
               "\"exposure_error_px\": %.4f, \"stage_readings_per_s\": %.1f, \"stage_reading_off_model_um\": %.5f}\n",
               full_median, full_p90, roi_median, roi_p90, seconds, frames / seconds, (unsigned long long)info.dropped,
               exposure_error_px(), readings / (end - t0 - 0.01), worst_um);
    }
    otf_stage_free(stage);
    otf_camera_free(camera);
    return 0;
}
