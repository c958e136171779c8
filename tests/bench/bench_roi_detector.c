/* The camera region of interest as the bead's position detector (roi+CAMERA,
 * otforce/detector.h), measured: one JSON object on stdout. The simulated rig's camera
 * reads 64 x 64 px around the trapped bead at 1000 frames/s.
 *   work_*        one read of a manual-clock world: the frame's grab (its rendering) and
 *                 its detection, with nothing waiting: the work a frame costs
 *   as_is, busy   a real-clock world read at 1 kHz for `seconds`, with the machine as it
 *                 is and with `busy` spinning processes: the frames the detector took a
 *                 second against the camera's 1000 (the same-run baseline), the frames it
 *                 dropped or found no bead in, the detection time, the latency from the
 *                 middle of the exposure to the offset, and the load average after
 * usage: bench_roi_detector [--seconds T] [--busy N] (default 5 s, 2 processes) */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "otf_bench.h"
#include "otforce/drivers.h"
#include "otforce/otforce.h"

#define ROI "fps=1000&roi=218,218,64,64"
#define MAX_SAMPLES 700000

static void check(int status, const char *what) {
    if (status != OTF_OK) {
        fprintf(stderr, "bench_roi_detector: %s: %s\n", what, otf_drivers_last_error());
        exit(1);
    }
}

static otf_sim_world *world_with_bead(const char *name, int32_t clock) {
    otf_sim_world_options o;
    otf_sim_world *w = NULL;
    int32_t id = 0;
    check(otf_sim_world_options_init(&o, sizeof o), "world options");
    o.clock = clock;
    check(otf_sim_world_new(&w, name, NULL, &o), "world");
    check(otf_sim_world_trap(&id, w), "trap");
    return w;
}

static otf_detector_sample info(void) {
    otf_detector_sample s;
    memset(&s, 0, sizeof s);
    s.struct_size = sizeof s;
    return s;
}

/* The work of a frame: each read of a manual world grabs, renders and detects the next. */
static void work(int frames, double *median_ms, double *p99_ms, double *detect_ms) {
    static double t[MAX_SAMPLES], d[MAX_SAMPLES];
    otf_sim_world *w = world_with_bead("bench-roi-work", OTF_SIM_CLOCK_MANUAL);
    otf_detector *det = NULL;
    double v[2];
    int k;
    check(otf_detector_open(&det, "roi+sim:?world=bench-roi-work&" ROI, NULL), "open");
    for (k = 0; k < frames; ++k) {
        otf_detector_sample s = info();
        const double start = otf_test_now_s();
        check(otf_detector_read(v, 2, &s, det), "read");
        t[k] = otf_test_now_s() - start;
        d[k] = s.detect_s;
    }
    *median_ms = 1e3 * otf_bench_quantile(t, frames, 0.5);
    *p99_ms = 1e3 * otf_bench_quantile(t, frames, 0.99);
    *detect_ms = 1e3 * otf_bench_quantile(d, frames, 0.5);
    otf_detector_free(det);
    otf_sim_world_free(w);
}

static void real_time(const char *name, double seconds, int busy) {
    static double latency[MAX_SAMPLES], detect[MAX_SAMPLES];
    pid_t spinners[64];
    char uri[128];
    otf_sim_world *w;
    otf_detector *det = NULL;
    otf_detector_sample first = info(), s = info();
    double v[2], t0, next, load[1] = {NAN};
    int n = 0, k, have = 0;
    uint64_t last = 0;
    for (k = 0; k < busy && k < 64; ++k)
        if ((spinners[k] = fork()) == 0)
            for (;;) {
            }
    snprintf(uri, sizeof uri, "roi+sim:?world=%s&" ROI "&min_rate_hz=1", name);
    w = world_with_bead(name, OTF_SIM_CLOCK_REAL);
    check(otf_detector_open(&det, uri, NULL), "open");
    t0 = otf_test_now_s();
    for (next = t0; otf_test_now_s() - t0 < seconds && n < MAX_SAMPLES;) {
        struct timespec wake;
        s = info();
        check(otf_detector_read(v, 2, &s, det), "read");
        if (!have) first = s;
        if (!have || s.index != last) latency[n] = s.latency_s, detect[n] = s.detect_s, ++n;
        have = 1;
        last = s.index;
        next += 0.001;
        wake.tv_sec = (time_t)next;
        wake.tv_nsec = (long)((next - floor(next)) * 1e9);
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, NULL);
    }
    getloadavg(load, 1);
    for (k = 0; k < busy && k < 64; ++k) kill(spinners[k], SIGKILL), waitpid(spinners[k], NULL, 0);
    {
        const double span = s.time_s - first.time_s;
        const double taken = (double)(s.index - first.index) - (double)(s.dropped - first.dropped) -
                             (double)(s.undetected - first.undetected);
        printf("\"%s\": {\"busy_processes\": %d, \"frame_rate_hz\": %.1f, \"camera_fps\": 1000, "
               "\"dropped\": %llu, \"undetected\": %llu, \"detect_ms_median\": %.3f, \"latency_ms_median\": %.3f, "
               "\"latency_ms_p99\": %.3f, \"load_average_1min\": %.2f}",
               busy ? "busy" : "as_is", busy, span > 0 ? taken / span : 0.0,
               (unsigned long long)(s.dropped - first.dropped), (unsigned long long)(s.undetected - first.undetected),
               1e3 * otf_bench_quantile(detect, n, 0.5), 1e3 * otf_bench_quantile(latency, n, 0.5), 1e3 * otf_bench_quantile(latency, n, 0.99),
               load[0]);
    }
    otf_detector_free(det);
    otf_sim_world_free(w);
}

int main(int argc, char **argv) {
    double seconds = 5, median = 0, p99 = 0, detect = 0;
    int busy = 2, k;
    for (k = 1; k < argc; ++k) {
        if (strcmp(argv[k], "--seconds") == 0 && k + 1 < argc) {
            seconds = atof(argv[++k]);
        } else if (strcmp(argv[k], "--busy") == 0 && k + 1 < argc) {
            busy = atoi(argv[++k]);
        } else {
            fprintf(stderr, "usage: bench_roi_detector [--seconds T] [--busy N]\n");
            return 2;
        }
    }
    if (!(seconds > 0 && seconds <= 600) || busy < 1 || busy > 64) {
        fprintf(stderr, "bench_roi_detector: --seconds takes (0, 600], --busy 1 to 64\n");
        return 2;
    }
    work(2000, &median, &p99, &detect);
    printf("{\"benchmark\": \"roi_detector\", \"work_grab_and_detect_median_ms\": %.3f, "
           "\"work_grab_and_detect_p99_ms\": %.3f, \"work_detect_median_ms\": %.3f, ",
           median, p99, detect);
    real_time("bench-roi-as-is", seconds, 0);
    printf(", ");
    real_time("bench-roi-busy", seconds, busy);
    printf("}\n");
    return 0;
}
