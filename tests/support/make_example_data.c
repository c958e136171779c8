/* Writes the example files in tests/data that the README's calibration walk-through and
 * the tool tests use, from synthetic data with known truth:
 *   ramps.csv    20 escape ramps of the paper's bead (1.75 um, 20 C, bulk, 10 pN/um,
 *                escape 3.3 pN +- 10 %), 20 um/s^2, recorded at 100 Hz
 *   heights.csv  escape speeds at 8 nominal heights: bulk 100 um/s, offset 1.6 um, 2 % noise
 *   trace.csv    32768 samples at 5 kHz of x (10 pN/um) and y (12 pN/um), point-sampled
 *   trials.csv   20 trials by 3 operators on the paper's curve 0.58 exp(-0.24 x) + 0.52,
 *                noise 0.04
 * usage: make_example_data DIR  (the outputs are committed; rerun only to change them) */
#include <stdio.h>

#include "synthetic.h"

#define RAMP_CAPACITY 400000
static int32_t ramp[RAMP_CAPACITY];
static double t[RAMP_CAPACITY], v[RAMP_CAPACITY], ox[RAMP_CAPACITY], oy[RAMP_CAPACITY];
static double x[32768], y[32768];

static FILE *open_out(const char *dir, const char *name) {
    char path[1024];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "w");
    if (f == NULL) {
        perror(path);
        exit(1);
    }
    return f;
}

int main(int argc, char **argv) {
    otf_test_rng rng = {2009};
    FILE *f;
    size_t i, n;
    double eta = 0, gamma = 0;
    if (argc != 2) {
        fprintf(stderr, "usage: make_example_data DIR\n");
        return 2;
    }
    n = otf_test_escape_ramps(ramp, t, v, ox, oy, RAMP_CAPACITY, 20, 1.75, 10.0, 3.3, 0.1, 20.0,
                              160.0, NULL, &rng);
    f = open_out(argv[1], "ramps.csv");
    fprintf(f, "ramp,t_s,stage_velocity_um_s,offset_x_um,offset_y_um\n");
    for (i = 0; i < n; ++i) {
        /* every 10th 1 kHz sample, and always the lost-bead marker that ends a ramp */
        if (i % 10 != 0 && !isnan(ox[i])) continue;
        if (isnan(ox[i]))
            fprintf(f, "%d,%.4f,%.3f,,\n", ramp[i], t[i], v[i]);
        else
            fprintf(f, "%d,%.4f,%.3f,%.5f,%.5f\n", ramp[i], t[i], v[i], ox[i], oy[i]);
    }
    fclose(f);

    f = open_out(argv[1], "heights.csv");
    fprintf(f, "nominal_height_um,escape_velocity_um_s\n");
    {
        const double h[8] = {0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0};
        for (i = 0; i < 8; ++i) {
            double factor = 0;
            otf_physics_wall_factor(&factor, OTF_WALL_PARALLEL, 1.75, h[i] + 1.6);
            fprintf(f, "%.2f,%.2f\n", h[i], 100.0 / factor * (1 + 0.02 * otf_test_normal(&rng)));
        }
    }
    fclose(f);

    otf_physics_water_viscosity(&eta, 20.0);
    otf_physics_stokes_drag(&gamma, 1.75, eta);
    otf_test_ou_trace(x, 32768, 10.0 / (6.283185307179586 * gamma), otf_test_kT(20.0) / gamma,
                      5000.0, 0.0, 1, &rng);
    otf_test_ou_trace(y, 32768, 12.0 / (6.283185307179586 * gamma), otf_test_kT(20.0) / gamma,
                      5000.0, 0.0, 1, &rng);
    f = open_out(argv[1], "trace.csv");
    fprintf(f, "x_um,y_um\n");
    for (i = 0; i < 32768; ++i) fprintf(f, "%.6f,%.6f\n", x[i], y[i]);
    fclose(f);

    f = open_out(argv[1], "trials.csv");
    fprintf(f, "trial,value\n");
    {
        int trial, op;
        for (trial = 1; trial <= 20; ++trial)
            for (op = 0; op < 3; ++op)
                fprintf(f, "%d,%.4f\n", trial,
                        0.58 * exp(-0.24 * trial) + 0.52 + 0.04 * otf_test_normal(&rng));
    }
    fclose(f);
    return 0;
}
