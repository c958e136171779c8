/* Calibration benchmark: prints one JSON object with the median time of
 *   - the learning-curve fit of 20 points (target <= 100 us), and
 *   - a power-spectrum calibration of 1e6 point samples (target <= 20 ms; pylake takes
 *     55-120 ms on the same kind of machine), plain and with the photodiode model (on the
 *     same trace, whose spectrum has no diode filter, and on a photodiode's trace, which
 *     has one: f_diode 5 kHz, alpha 0.3, as unit.test_calibration), each also as the
 *     process's CPU time (_cpu_ms), which other programs on a shared machine disturb less,
 * each next to a baseline measured in the same run on the same data, so the figures can be
 * compared across machines: one pass computing the variance of the 1e6 samples (the
 * memory-bound floor of any calibration), and 20 evaluations of the model's sum of squares.
 * usage: bench_calibration [repeats]   (default 31) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "synthetic.h"

static double clock_s(clockid_t clock) {
    struct timespec ts;
    clock_gettime(clock, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static double now_s(void) { return clock_s(CLOCK_MONOTONIC); }

static int compare(const void *a, const void *b) {
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *t, int n) {
    qsort(t, (size_t)n, sizeof *t, compare);
    return t[n / 2];
}

static volatile double sink;

/* The median wall-clock and CPU time of a power-spectrum calibration of x at 50 kHz, ms;
 * -1 if it fails. */
static double psd_median_ms(const otf_psd_options *o, const double *x, size_t n, double *times,
                            int repeats, double *cpu_ms) {
    double *cpu = times + repeats;
    int r;
    for (r = 0; r < repeats; ++r) {
        otf_psd_result res;
        double t0, c0;
        res.struct_size = sizeof res;
        t0 = now_s();
        c0 = clock_s(CLOCK_PROCESS_CPUTIME_ID);
        if (otf_psd_calibrate(&res, o, x, n, 50000.0) != OTF_OK) return -1;
        cpu[r] = clock_s(CLOCK_PROCESS_CPUTIME_ID) - c0;
        times[r] = now_s() - t0;
        sink = res.stiffness_pN_per_um;
    }
    *cpu_ms = 1e3 * median(cpu, repeats);
    return 1e3 * median(times, repeats);
}

int main(int argc, char **argv) {
    const int repeats = argc > 1 ? atoi(argv[1]) : 31;
    const size_t n = 1000000;
    double *x = malloc(n * sizeof *x), *times = malloc(2 * (size_t)repeats * sizeof *times);
    double trial[20], value[20], learn_us, ssr_us, psd_ms, diode_ms, diode_data_ms, var_ms, gamma = 0, eta = 0;
    double psd_cpu_ms, diode_cpu_ms, diode_data_cpu_ms;
    otf_test_rng rng = {1};
    otf_psd_options o;
    int r, i;
    size_t k;
    if (x == NULL || times == NULL || repeats < 1) return 1;

    for (i = 0; i < 20; ++i) {
        trial[i] = i + 1;
        value[i] = 0.58 * exp(-0.24 * trial[i]) + 0.52 + 0.02 * otf_test_normal(&rng);
    }
    for (r = 0; r < repeats; ++r) {
        otf_learning_fit fit;
        double t0;
        fit.struct_size = sizeof fit;
        t0 = now_s();
        if (otf_learning_fit_curve(&fit, trial, value, 20, 0.05) != OTF_OK) return 1;
        times[r] = now_s() - t0;
        sink = fit.b;
    }
    learn_us = 1e6 * median(times, repeats);
    for (r = 0; r < repeats; ++r) { /* baseline: 20 sums of squares of the model */
        double t0 = now_s(), total = 0;
        int e;
        for (e = 0; e < 20; ++e)
            for (i = 0; i < 20; ++i) {
                const double d = value[i] - (0.58 * exp(-(0.24 + 1e-3 * e) * trial[i]) + 0.52);
                total += d * d;
            }
        times[r] = now_s() - t0;
        sink = total;
    }
    ssr_us = 1e6 * median(times, repeats);

    /* 1e6 samples at 50 kHz, 0.5 um bead at 100 pN/um, fitted to 23 kHz (test_calibration). */
    otf_physics_water_viscosity(&eta, 20.0);
    otf_physics_stokes_drag(&gamma, 0.5, eta);
    otf_test_ou_trace(x, n, 100.0 / (6.283185307179586 * gamma), otf_test_kT(20.0) / gamma, 50000.0,
                      0.0, 1, &rng);
    otf_psd_options_init(&o, sizeof o);
    o.radius_um = 0.5;
    o.fit_max_hz = 23000;
    psd_ms = psd_median_ms(&o, x, n, times, repeats, &psd_cpu_ms);
    o.detector = OTF_PSD_DETECTOR_DIODE; /* the photodiode model: two more parameters */
    diode_ms = psd_median_ms(&o, x, n, times, repeats, &diode_cpu_ms);
    if (psd_ms < 0 || diode_ms < 0) return 1;
    for (r = 0; r < repeats; ++r) { /* baseline: one variance pass */
        double t0 = now_s(), s = 0, s2 = 0;
        for (k = 0; k < n; ++k) {
            s += x[k];
            s2 += x[k] * x[k];
        }
        times[r] = now_s() - t0;
        sink = s2 - s * s / n;
    }
    var_ms = 1e3 * median(times, repeats);
    /* A photodiode's trace, whose filter the diode model has to find. */
    otf_test_diode_trace(x, n, 100.0 / (6.283185307179586 * gamma), otf_test_kT(20.0) / gamma,
                         50000.0, 5000.0, 0.3, 16, 0.0, 0.0, &rng);
    diode_data_ms = psd_median_ms(&o, x, n, times, repeats, &diode_data_cpu_ms);
    if (diode_data_ms < 0) return 1;

    printf("{\"repeats\": %d, "
           "\"learning_fit_20_points_us\": %.2f, \"learning_fit_target_us\": 100, "
           "\"baseline_20_ssr_evaluations_us\": %.3f, "
           "\"psd_calibration_1e6_samples_ms\": %.2f, \"psd_calibration_target_ms\": 20, "
           "\"psd_diode_calibration_1e6_samples_ms\": %.2f, "
           "\"psd_diode_data_1e6_samples_ms\": %.2f, "
           "\"psd_calibration_1e6_samples_cpu_ms\": %.2f, "
           "\"psd_diode_calibration_1e6_samples_cpu_ms\": %.2f, "
           "\"psd_diode_data_1e6_samples_cpu_ms\": %.2f, "
           "\"baseline_variance_1e6_samples_ms\": %.3f, \"psd_over_baseline\": %.1f}\n",
           repeats, learn_us, ssr_us, psd_ms, diode_ms, diode_data_ms, psd_cpu_ms, diode_cpu_ms,
           diode_data_cpu_ms, var_ms, psd_ms / var_ms);
    free(x);
    free(times);
    return 0;
}
