/* Calibration (otforce/calibration.h) on synthetic data with known truth: escape ramps
 * from the finite-escape-force trap model, escape speeds against height, and
 * Ornstein-Uhlenbeck traces point-sampled and camera-blurred; plus every bad-input path. */
#include <math.h>
#include <stdlib.h>

#include <fftw3.h>

#include "otf_test.h"
#include "synthetic.h"

#define MAX_SAMPLES 400000

typedef struct ramps {
    int32_t ramp[MAX_SAMPLES];
    double t[MAX_SAMPLES], v[MAX_SAMPLES], ox[MAX_SAMPLES], oy[MAX_SAMPLES];
    double truth[64];
    size_t n;
} ramps;

static double bulk_gamma(double radius_um) {
    double eta = 0, gamma = 0;
    OTF_ASSERT_OK(otf_physics_water_viscosity(&eta, 20.0));
    OTF_ASSERT_OK(otf_physics_stokes_drag(&gamma, radius_um, eta));
    return gamma;
}

/* 30 ramps at 20 um/s^2 of the paper's bead: kappa 10 pN/um, escape 3.3 pN +- 10 %
 * (the +-20 % scatter of physics.md section 6 as a 2-sigma range), so v_esc ~ N(99.9, 10). */
static ramps *make_ramps(int count, uint64_t seed) {
    ramps *r = malloc(sizeof *r);
    otf_test_rng rng;
    rng.state = seed;
    ck_assert_ptr_nonnull(r);
    r->n = otf_test_escape_ramps(r->ramp, r->t, r->v, r->ox, r->oy, MAX_SAMPLES, count, 1.75,
                                 10.0, 3.3, 0.1, 20.0, 160.0, r->truth, &rng);
    return r;
}

static otf_escape_result calibrate(const ramps *r, const otf_escape_options *o, double *per_ramp,
                                   size_t capacity) {
    otf_escape_result res;
    memset(&res, 0, sizeof res);
    res.struct_size = sizeof res;
    OTF_ASSERT_OK(otf_escape_calibrate(&res, per_ramp, capacity, o, r->ramp, r->t, r->v, r->ox,
                                       r->oy, r->n));
    return res;
}

START_TEST(escape_recovers_truth) {
    ramps *r = make_ramps(30, 11);
    double per_ramp[30], mean = 0, sd = 0, worst = 0;
    const double gamma = bulk_gamma(1.75);
    int i;
    otf_escape_result res = calibrate(r, NULL, per_ramp, 30);
    for (i = 0; i < 30; ++i) mean += r->truth[i] / 30;
    for (i = 0; i < 30; ++i) sd += (r->truth[i] - mean) * (r->truth[i] - mean) / 29;
    sd = sqrt(sd);
    for (i = 0; i < 30; ++i) worst = fmax(worst, fabs(per_ramp[i] - r->truth[i]) / r->truth[i]);
    ck_assert_int_eq(res.converged, 1);
    ck_assert_int_eq(res.ramp_count, 30);
    ck_assert_int_eq(res.escaped_count, 30);
    /* Each detected escape lies within 6 % of that ramp's F/gamma: Brownian kicks let a bead
     * out a little early, and crossing the force maximum takes tens of ms while the ramp
     * rises (physics.md section 6: escape depends on ramp rate). */
    ck_assert_msg(worst < 0.06, "worst per-ramp error %g", worst);
    /* The fit reproduces the sample it saw: median and spread within 3 % and 15 %. */
    ck_assert_msg(fabs(res.escape_velocity_um_s - mean) < 0.03 * mean, "median %g, truth %g",
                  res.escape_velocity_um_s, mean);
    ck_assert_msg(fabs(res.escape_velocity_spread_um_s - sd) < 0.15 * sd, "spread %g, truth %g",
                  res.escape_velocity_spread_um_s, sd);
    /* Its error is about sd / sqrt(30) and the interval contains the median. */
    ck_assert_double_eq_tol(res.escape_velocity_err_um_s, sd / sqrt(30.0), 0.4 * sd / sqrt(30.0));
    ck_assert(res.escape_velocity_low_um_s < res.escape_velocity_um_s &&
              res.escape_velocity_um_s < res.escape_velocity_high_um_s);
    ck_assert(res.escape_velocity_spread_low_um_s < res.escape_velocity_spread_um_s &&
              res.escape_velocity_spread_um_s < res.escape_velocity_spread_high_um_s);
    /* Escape force gamma v and the drag-method stiffness (10 pN/um; the Gaussian well is
     * softer than Hooke by up to 1.7 % at 30 % of escape). */
    ck_assert_double_eq_tol(res.escape_force_pN, gamma * res.escape_velocity_um_s, 1e-12);
    ck_assert_double_eq_tol(res.escape_force_pN, 3.3, 0.1);
    ck_assert_msg(fabs(res.stiffness_pN_per_um - 10.0) < 0.3, "stiffness %g +- %g",
                  res.stiffness_pN_per_um, res.stiffness_err_pN_per_um);
    ck_assert(res.stiffness_err_pN_per_um > 0 && res.stiffness_err_pN_per_um < 0.3);
    /* Limits at the paper's working height (h/r = 1.1): v_bulk / 2.36, a governor below it,
     * and the haptic damping clamped to the Phantom Omni's stable 0.005 N s/mm (physics.md
     * section 4). */
    ck_assert_double_eq_tol(res.faxen_factor, 2.3603, 1e-4);
    ck_assert_double_eq_tol(res.max_velocity_um_s, res.escape_velocity_um_s / res.faxen_factor, 1e-9);
    ck_assert(res.governor_velocity_um_s < res.max_velocity_um_s);
    ck_assert_double_eq_tol(res.governor_velocity_um_s,
                            (res.escape_velocity_um_s - 2.326 * res.escape_velocity_spread_um_s) /
                                res.faxen_factor, 0.01);
    ck_assert(res.haptic_damping_Ns_per_mm == 0.005);
    free(r);
}
END_TEST

/* The logistic model, a safety margin and a higher damping limit; and ramps that end below
 * escape are censored, not dropped: the fit still finds the median. */
START_TEST(escape_options_and_censoring) {
    ramps *r = make_ramps(30, 12);
    otf_escape_options o;
    otf_escape_result normal, logistic, censored;
    size_t i, kept = 0;
    OTF_ASSERT_OK(otf_escape_options_init(&o, sizeof o));
    normal = calibrate(r, &o, NULL, 0);
    o.distribution = OTF_ESCAPE_LOGISTIC;
    o.safety_margin = 0.2;
    o.max_stable_damping_Ns_per_mm = 1.0;
    logistic = calibrate(r, &o, NULL, 0);
    ck_assert_int_eq(logistic.converged, 1);
    ck_assert_double_eq_tol(logistic.escape_velocity_um_s, normal.escape_velocity_um_s, 2.0);
    ck_assert_double_eq_tol(logistic.max_velocity_um_s,
                            0.8 * logistic.escape_velocity_um_s / logistic.faxen_factor, 1e-9);
    /* 2 N over the stylus speed limit (physics.md section 4: b = 2 N / 70 mm/s at 42 um/s). */
    ck_assert_double_eq_tol(logistic.haptic_damping_Ns_per_mm,
                            2.0 / (logistic.max_velocity_um_s * 1000.0 / 600.0), 1e-12);
    /* Cut every ramp at 100 um/s: about half never escape. */
    for (i = 0; i < r->n; ++i) {
        if (r->v[i] > 100.0) continue;
        r->ramp[kept] = r->ramp[i];
        r->t[kept] = r->t[i];
        r->v[kept] = r->v[i];
        r->ox[kept] = r->ox[i];
        r->oy[kept] = r->oy[i];
        ++kept;
    }
    r->n = kept;
    censored = calibrate(r, NULL, NULL, 0);
    ck_assert_int_eq(censored.converged, 1);
    ck_assert_int_lt(censored.escaped_count, 25);
    ck_assert_int_gt(censored.escaped_count, 5);
    ck_assert_msg(fabs(censored.escape_velocity_um_s - normal.escape_velocity_um_s) <
                      3 * censored.escape_velocity_err_um_s,
                  "censored median %g +- %g, full %g", censored.escape_velocity_um_s,
                  censored.escape_velocity_err_um_s, normal.escape_velocity_um_s);
    free(r);
}
END_TEST

/* The calibration makes a trap model that escapes where the ramps did. */
START_TEST(escape_to_trap_model) {
    ramps *r = make_ramps(20, 13);
    otf_escape_result res = calibrate(r, NULL, NULL, 0);
    otf_trap_options t;
    otf_trap *trap = NULL;
    OTF_ASSERT_OK(otf_trap_options_init(&t, sizeof t));
    OTF_ASSERT_OK(otf_escape_trap_options(&t, &res, NULL));
    ck_assert(t.escape_force_pN == res.escape_force_pN);
    ck_assert(t.stiffness_x_pN_per_um == res.stiffness_pN_per_um);
    ck_assert(t.height_um == 1.925);
    ck_assert(t.stiffness_z_pN_per_um == 2.5); /* kept */
    OTF_ASSERT_OK(otf_trap_new(&trap, &t));
    otf_trap_free(trap);
    res.converged = 0;
    OTF_ASSERT_FAILS(otf_escape_trap_options(&t, &res, NULL), OTF_E_DOMAIN, "did not converge");
    free(r);
}
END_TEST

START_TEST(escape_bad_input) {
    ramps *r = make_ramps(4, 14);
    otf_escape_options o;
    otf_escape_result res;
    double small[2];
    memset(&res, 0, sizeof res);
    res.struct_size = sizeof res;
    OTF_ASSERT_FAILS(otf_escape_calibrate(&res, NULL, 0, NULL, r->ramp, r->t, r->v, r->ox, r->oy, 0),
                     OTF_E_DOMAIN, "at least 3 escapes");
    OTF_ASSERT_FAILS(otf_escape_calibrate(NULL, NULL, 0, NULL, r->ramp, r->t, r->v, r->ox, r->oy, r->n),
                     OTF_E_NULL, "out");
    OTF_ASSERT_FAILS(otf_escape_calibrate(&res, NULL, 0, NULL, r->ramp, NULL, r->v, r->ox, r->oy, r->n),
                     OTF_E_NULL, "t_s");
    OTF_ASSERT_FAILS(otf_escape_calibrate(&res, small, 2, NULL, r->ramp, r->t, r->v, r->ox, r->oy, r->n),
                     OTF_E_CAPACITY, "out_ramp_escape_um_s");
    OTF_ASSERT_OK(otf_escape_options_init(&o, sizeof o));
    o.working_height_um = 1.5;
    OTF_ASSERT_FAILS(otf_escape_calibrate(&res, NULL, 0, &o, r->ramp, r->t, r->v, r->ox, r->oy, r->n),
                     OTF_E_DOMAIN, "height_um");
    OTF_ASSERT_OK(otf_escape_options_init(&o, sizeof o));
    o.radius_um = -1;
    OTF_ASSERT_FAILS(otf_escape_calibrate(&res, NULL, 0, &o, r->ramp, r->t, r->v, r->ox, r->oy, r->n),
                     OTF_E_DOMAIN, "radius_um");
    OTF_ASSERT_OK(otf_escape_options_init(&o, sizeof o));
    o.distribution = 7;
    OTF_ASSERT_FAILS(otf_escape_calibrate(&res, NULL, 0, &o, r->ramp, r->t, r->v, r->ox, r->oy, r->n),
                     OTF_E_INVALID_ARG, "distribution");
    OTF_ASSERT_OK(otf_escape_options_init(&o, sizeof o));
    o.confidence = 1.0;
    OTF_ASSERT_FAILS(otf_escape_calibrate(&res, NULL, 0, &o, r->ramp, r->t, r->v, r->ox, r->oy, r->n),
                     OTF_E_DOMAIN, "confidence");
    r->v[3] = NAN;
    OTF_ASSERT_FAILS(otf_escape_calibrate(&res, NULL, 0, NULL, r->ramp, r->t, r->v, r->ox, r->oy, r->n),
                     OTF_E_INVALID_ARG, "sample 3");
    r->v[3] = 1.0;
    r->ox[5] = INFINITY;
    OTF_ASSERT_FAILS(otf_escape_calibrate(&res, NULL, 0, NULL, r->ramp, r->t, r->v, r->ox, r->oy, r->n),
                     OTF_E_INVALID_ARG, "sample 5");
    r->ox[5] = 0.0;
    /* No ramp reaches escape: nothing to fit, said so. */
    OTF_ASSERT_FAILS(otf_escape_calibrate(&res, NULL, 0, NULL, r->ramp, r->t, r->v, r->ox, r->oy, 40),
                     OTF_E_DOMAIN, "escaped");
    /* A lone sample is no ramp. */
    r->ramp[0] = 99;
    OTF_ASSERT_FAILS(otf_escape_calibrate(&res, NULL, 0, NULL, r->ramp, r->t, r->v, r->ox, r->oy, r->n),
                     OTF_E_DOMAIN, "ramp 99");
    free(r);
}
END_TEST

/* ---- heights ------------------------------------------------------------------------- */

static double faxen(double r, double h) {
    double f = 0;
    OTF_ASSERT_OK(otf_physics_wall_factor(&f, OTF_WALL_PARALLEL, r, h));
    return f;
}

START_TEST(heights_exact_and_noisy) {
    double h[8] = {0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0}, v[8], residuals[8];
    otf_test_rng rng = {5};
    otf_height_fit fit;
    int i, trial;
    memset(&fit, 0, sizeof fit);
    fit.struct_size = sizeof fit;
    for (i = 0; i < 8; ++i) v[i] = 100.0 / faxen(1.75, h[i] + 1.6);
    OTF_ASSERT_OK(otf_height_fit_escapes(&fit, residuals, 8, 1.75, h, v, 8));
    ck_assert_int_eq(fit.converged, 1);
    ck_assert_double_eq_tol(fit.bulk_escape_velocity_um_s, 100.0, 1e-5);
    ck_assert_double_eq_tol(fit.height_offset_um, 1.6, 1e-6);
    ck_assert(fit.rms_residual_um_s < 1e-6);
    /* 2 % noise, many times: within 4 standard errors each time. */
    for (trial = 0; trial < 50; ++trial) {
        double truth = otf_test_uniform(&rng, 1.3, 3.0); /* h > r at h[0] */
        for (i = 0; i < 8; ++i) v[i] = 100.0 / faxen(1.75, h[i] + truth) * (1 + 0.02 * otf_test_normal(&rng));
        OTF_ASSERT_OK(otf_height_fit_escapes(&fit, residuals, 8, 1.75, h, v, 8));
        ck_assert_int_eq(fit.converged, 1);
        ck_assert_msg(fabs(fit.height_offset_um - truth) < 4 * fit.height_offset_err_um,
                      "offset %g +- %g, truth %g", fit.height_offset_um, fit.height_offset_err_um, truth);
        ck_assert(fabs(fit.bulk_escape_velocity_um_s - 100) < 4 * fit.bulk_escape_velocity_err_um_s);
        ck_assert_double_eq_tol(residuals[0], v[0] - fit.bulk_escape_velocity_um_s /
                                                        faxen(1.75, h[0] + fit.height_offset_um), 1e-9);
    }
}
END_TEST

START_TEST(heights_bad_input) {
    double h[4] = {1, 2, 3, 4}, v[4] = {40, 60, 70, 80}, flat[4] = {2, 2, 2, 2}, res[4];
    otf_height_fit fit;
    memset(&fit, 0, sizeof fit);
    fit.struct_size = sizeof fit;
    OTF_ASSERT_FAILS(otf_height_fit_escapes(&fit, NULL, 0, 1.75, h, v, 2), OTF_E_DOMAIN, "at least 3");
    OTF_ASSERT_FAILS(otf_height_fit_escapes(&fit, NULL, 0, -1.0, h, v, 4), OTF_E_DOMAIN, "radius_um");
    OTF_ASSERT_FAILS(otf_height_fit_escapes(&fit, NULL, 0, 1.75, flat, v, 4), OTF_E_DOMAIN, "same");
    OTF_ASSERT_FAILS(otf_height_fit_escapes(&fit, res, 3, 1.75, h, v, 4), OTF_E_CAPACITY, "out_residuals");
    OTF_ASSERT_FAILS(otf_height_fit_escapes(&fit, NULL, 0, 1.75, NULL, v, 4), OTF_E_NULL, "nominal");
    v[1] = NAN;
    OTF_ASSERT_FAILS(otf_height_fit_escapes(&fit, NULL, 0, 1.75, h, v, 4), OTF_E_INVALID_ARG, "point 1");
    v[1] = -5;
    OTF_ASSERT_FAILS(otf_height_fit_escapes(&fit, NULL, 0, 1.75, h, v, 4), OTF_E_DOMAIN, "point 1");
    /* Speeds that do not fall toward the glass cannot pin the offset: flagged, not trusted. */
    v[0] = v[1] = v[2] = v[3] = 100.0;
    OTF_ASSERT_OK(otf_height_fit_escapes(&fit, NULL, 0, 1.75, h, v, 4));
    ck_assert_int_eq(fit.converged, 0);
}
END_TEST

/* ---- power spectrum ------------------------------------------------------------------- */

static otf_psd_result psd(const double *x, size_t n, double fs, const otf_psd_options *o) {
    otf_psd_result r;
    memset(&r, 0, sizeof r);
    r.struct_size = sizeof r;
    OTF_ASSERT_OK(otf_psd_calibrate(&r, o, x, n, fs));
    return r;
}

/* Point-sampled 50 kHz, fitted up to 23 kHz: the case where an aliasing-free Lorentzian is
 * 32 % off. A 0.5 um bead at 100 pN/um: f_c = 1686 Hz. Ours is within 1 %. */
START_TEST(psd_point_sampled_aliasing) {
    const size_t n = 1000000;
    const double fs = 50000, r_um = 0.5, kappa = 100.0;
    double *x = malloc(n * sizeof *x), gamma = bulk_gamma(r_um);
    const double fc = kappa / (2 * 3.14159265358979 * gamma), D = otf_test_kT(20.0) / gamma;
    otf_test_rng rng = {21};
    otf_psd_options o;
    otf_psd_result r;
    ck_assert_ptr_nonnull(x);
    otf_test_ou_trace(x, n, fc, D, fs, 0.0, 1, &rng);
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    o.radius_um = r_um;
    o.fit_max_hz = 23000;
    r = psd(x, n, fs, &o);
    ck_assert_int_eq(r.converged, 1);
    ck_assert_msg(fabs(r.stiffness_pN_per_um / kappa - 1) < 0.01, "kappa %g +- %g", r.stiffness_pN_per_um,
                  r.stiffness_err_pN_per_um);
    ck_assert(fabs(r.stiffness_pN_per_um - kappa) < 4 * r.stiffness_err_pN_per_um);
    ck_assert(r.stiffness_err_pN_per_um < 0.01 * kappa);
    ck_assert_msg(fabs(r.diffusion_um2_per_s / D - 1) < 0.01, "D %g, truth %g", r.diffusion_um2_per_s, D);
    ck_assert_double_eq_tol(r.diffusion_expected_um2_per_s, D, 1e-12);
    ck_assert_msg(fabs(r.equipartition_stiffness_pN_per_um / kappa - 1) < 4 * r.equipartition_stiffness_err_pN_per_um / kappa,
                  "equipartition %g +- %g", r.equipartition_stiffness_pN_per_um, r.equipartition_stiffness_err_pN_per_um);
    ck_assert_int_ge(r.block_count, 32);
    free(x);
}
END_TEST

/* Camera data: 100 frames/s with 10 ms exposure, the paper's bead at 5 pN/um (f_c 24 Hz).
 * With the exposure term the fit recovers kappa; without it, it is far off. Near the glass
 * (h/r 1.5) the wall-corrected gamma gives the right kappa too. */
START_TEST(psd_camera_blur_and_wall) {
    const size_t n = 60000;
    const double fs = 100, kappa = 5.0, h = 1.5 * 1.75;
    double *x = malloc(n * sizeof *x);
    const double gamma = bulk_gamma(1.75) * faxen(1.75, h);
    const double fc = kappa / (2 * 3.14159265358979 * gamma), D = otf_test_kT(20.0) / gamma;
    otf_test_rng rng = {22};
    otf_psd_options o;
    otf_psd_result blurred, naive;
    ck_assert_ptr_nonnull(x);
    otf_test_ou_trace(x, n, fc, D, fs, 0.01, 64, &rng);
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    o.height_um = h;
    o.camera_exposure_s = 0.01;
    blurred = psd(x, n, fs, &o);
    ck_assert_int_eq(blurred.converged, 1);
    ck_assert_msg(fabs(blurred.stiffness_pN_per_um / kappa - 1) < 0.03, "kappa %g +- %g",
                  blurred.stiffness_pN_per_um, blurred.stiffness_err_pN_per_um);
    ck_assert(fabs(blurred.stiffness_pN_per_um - kappa) < 4 * blurred.stiffness_err_pN_per_um);
    ck_assert_double_eq_tol(blurred.drag_pN_s_per_um, gamma, 1e-12);
    o.camera_exposure_s = 0.0;
    naive = psd(x, n, fs, &o);
    ck_assert_msg(fabs(naive.stiffness_pN_per_um / kappa - 1) > 0.1, "naive kappa %g", naive.stiffness_pN_per_um);
    free(x);
}
END_TEST

/* A camera's positions carry white localisation noise: the simulated rig's vision adds
 * about 6 % of the bead's blurred variance at SNR 20. Here 250 frames/s with a 4 ms
 * exposure (the rig's run-active), kappa 10 pN/um, and white noise of 5 nm s.d. With the
 * fitted floor, kappa is within 3 standard errors and 6 %, the floor gives the noise's
 * variance back (floor x f_s) and equipartition, with the floor taken out and the blur
 * restored, is within 5 %; without it, f_c is pushed up by more than 3 standard errors. */
START_TEST(psd_camera_noise_floor) {
    const size_t n = 100000;
    const double fs = 250, kappa = 10.0, noise_um = 0.005;
    double *x = malloc(n * sizeof *x);
    const double gamma = bulk_gamma(1.75);
    const double fc = kappa / (2 * 3.14159265358979 * gamma), D = otf_test_kT(20.0) / gamma;
    otf_test_rng rng = {23};
    otf_psd_options o;
    otf_psd_result floor, plain;
    size_t i;
    ck_assert_ptr_nonnull(x);
    otf_test_ou_trace(x, n, fc, D, fs, 0.004, 64, &rng);
    for (i = 0; i < n; ++i) x[i] += noise_um * otf_test_normal(&rng);
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    ck_assert_int_eq(o.noise_floor, 0);
    o.camera_exposure_s = 0.004;
    o.noise_floor = 1;
    floor = psd(x, n, fs, &o);
    ck_assert_int_eq(floor.converged, 1);
    ck_assert_msg(fabs(floor.stiffness_pN_per_um - kappa) < 3 * floor.stiffness_err_pN_per_um &&
                      fabs(floor.stiffness_pN_per_um / kappa - 1) < 0.06,
                  "kappa %g +- %g", floor.stiffness_pN_per_um, floor.stiffness_err_pN_per_um);
    ck_assert_msg(fabs(floor.noise_floor_per_hz * fs - noise_um * noise_um) < 3 * floor.noise_floor_err_per_hz * fs,
                  "floor %g +- %g um^2/Hz: variance %g, truth %g", floor.noise_floor_per_hz, floor.noise_floor_err_per_hz,
                  floor.noise_floor_per_hz * fs, noise_um * noise_um);
    ck_assert_msg(fabs(floor.equipartition_stiffness_pN_per_um / kappa - 1) < 0.05, "equipartition %g",
                  floor.equipartition_stiffness_pN_per_um);
    o.noise_floor = 0;
    plain = psd(x, n, fs, &o);
    ck_assert_double_eq(plain.noise_floor_per_hz, 0);
    ck_assert_msg(plain.corner_frequency_hz - fc > 3 * plain.corner_frequency_err_hz, "f_c %g +- %g without the floor, truth %g",
                  plain.corner_frequency_hz, plain.corner_frequency_err_hz, fc);
    o.noise_floor = 2;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&plain, &o, x, n, fs), OTF_E_INVALID_ARG, "noise_floor");
    free(x);
}
END_TEST

/* The hydrodynamically correct spectrum (Berg-Sorensen and Flyvbjerg 2004, eq. 28). */
static double hydro_power(double f, double fc, double D, double f_nu, double f_m) {
    const double w = sqrt(f / f_nu), a = fc - f * w - f * f / f_m, b = f + f * w;
    return D / (2 * 3.14159265358979 * 3.14159265358979) * (1 + w) / (a * a + b * b);
}

/* A Gaussian trace whose periodogram has exactly the expectation S_k, the aliased
 * hydrodynamic spectrum (800 images): random Fourier coefficients, then one inverse FFT. */
static void hydro_trace(double *x, size_t n, double fs, double fc, double D, double f_nu,
                        double f_m, otf_test_rng *rng) {
    fftw_complex *spectrum = fftw_alloc_complex(n / 2 + 1);
    fftw_plan plan = fftw_plan_dft_c2r_1d((int)n, spectrum, x, FFTW_ESTIMATE);
    size_t k, i;
    int m;
    for (k = 0; k <= n / 2; ++k) {
        const double f = (double)k * fs / (double)n;
        double power = 0, variance;
        for (m = -400; m <= 400; ++m) power += hydro_power(fabs(f + m * fs), fc, D, f_nu, f_m);
        variance = (double)n * fs * power; /* E|X_k|^2 for the periodogram |X_k|^2 / (n fs) */
        if (k == 0 || k == n / 2) {
            spectrum[k][0] = sqrt(variance) * otf_test_normal(rng);
            spectrum[k][1] = 0;
        } else {
            spectrum[k][0] = sqrt(variance / 2) * otf_test_normal(rng);
            spectrum[k][1] = sqrt(variance / 2) * otf_test_normal(rng);
        }
    }
    fftw_execute(plan);
    for (i = 0; i < n; ++i) x[i] /= (double)n;
    fftw_destroy_plan(plan);
    fftw_free(spectrum);
}

/* A 1.75 um bead at 100 pN/um sampled at 50 kHz and fitted to 23 kHz, where the drag's
 * frequency dependence (f_nu = 104 kHz) and the bead's inertia matter: with the
 * hydrodynamic model kappa comes back within 4 SE and 3 %; the Stokes model is off by more
 * than 5 SE. */
START_TEST(psd_hydrodynamic_correction) {
    const size_t n = 1u << 18;
    const double fs = 50000, r = 1.75e-6, kappa = 100.0, rho_f = 998.2, rho_b = 1050.0;
    double *x = fftw_alloc_real(n), eta = 0;
    const double gamma = bulk_gamma(1.75), fc = kappa / (2 * 3.14159265358979 * gamma);
    const double D = otf_test_kT(20.0) / gamma;
    double f_nu, f_m;
    otf_test_rng rng = {26};
    otf_psd_options o;
    otf_psd_result hydro, stokes;
    ck_assert_ptr_nonnull(x);
    OTF_ASSERT_OK(otf_physics_water_viscosity(&eta, 20.0));
    f_nu = eta / (3.14159265358979 * rho_f * r * r);
    f_m = 6 * 3.14159265358979 * eta * r /
          (2 * 3.14159265358979 * 3.14159265358979 * r * r * r * (4.0 / 3 * rho_b + 2.0 / 3 * rho_f));
    hydro_trace(x, n, fs, fc, D, f_nu, f_m, &rng);
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    o.fit_max_hz = 23000;
    o.hydrodynamic = 1;
    hydro = psd(x, n, fs, &o);
    ck_assert_int_eq(hydro.converged, 1);
    ck_assert_msg(fabs(hydro.stiffness_pN_per_um - kappa) < 4 * hydro.stiffness_err_pN_per_um &&
                      fabs(hydro.stiffness_pN_per_um / kappa - 1) < 0.03,
                  "hydrodynamic kappa %g +- %g", hydro.stiffness_pN_per_um, hydro.stiffness_err_pN_per_um);
    ck_assert_msg(fabs(hydro.diffusion_um2_per_s / D - 1) < 0.03, "D %g, truth %g", hydro.diffusion_um2_per_s, D);
    o.hydrodynamic = 0;
    stokes = psd(x, n, fs, &o);
    ck_assert_msg(fabs(stokes.stiffness_pN_per_um - kappa) > 5 * stokes.stiffness_err_pN_per_um,
                  "Stokes kappa %g +- %g", stokes.stiffness_pN_per_um, stokes.stiffness_err_pN_per_um);
    /* Modelled in bulk for point samples only. */
    o.hydrodynamic = 1;
    o.height_um = 3.0;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&hydro, &o, x, n, fs), OTF_E_DOMAIN, "hydrodynamic");
    o.height_um = 0;
    {   /* 8 blocks of 131072: 65535 points, more than the hydrodynamic tables take */
        const size_t big = 1u << 20;
        double *noise = malloc(big * sizeof *noise);
        size_t i;
        ck_assert_ptr_nonnull(noise);
        for (i = 0; i < big; ++i) noise[i] = otf_test_normal(&rng);
        o.block_length = big / 8;
        o.fit_max_hz = 0;
        OTF_ASSERT_FAILS(otf_psd_calibrate(&hydro, &o, noise, big, fs), OTF_E_DOMAIN,
                         "shorter block_length");
        o.block_length = 0;
        free(noise);
    }
    o.hydrodynamic = 2;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&hydro, &o, x, n, fs), OTF_E_INVALID_ARG, "hydrodynamic");
    fftw_free(x);
}
END_TEST


/* Photodiode traces (Berg-Sorensen et al. 2003) in volts, point-sampled: a 0.5 um bead at
 * 100 pN/um (f_c 1686 Hz) seen through the diode's filter, for two diodes and rates. With
 * the diode model, kappa, f_c and Rd come back within 2 % and 3 SE, with the diode's own
 * parameters; without it the fit is flagged (backing below 1 %). */
START_TEST(psd_diode_filter_volts) {
    const size_t n = 1u << 20;
    const double kappa = 100.0, r_um = 0.5, rd_um_per_V = 0.8;
    const double cases[2][3] = {{50000, 5000, 0.3}, {100000, 10000, 0.6}}; /* fs, f_diode, alpha */
    double *x = malloc(n * sizeof *x), gamma = bulk_gamma(r_um);
    const double fc = kappa / (2 * 3.14159265358979 * gamma), D = otf_test_kT(20.0) / gamma;
    int c;
    size_t i;
    ck_assert_ptr_nonnull(x);
    for (c = 0; c < 2; ++c) {
        const double fs = cases[c][0], f_diode = cases[c][1], alpha = cases[c][2];
        otf_test_rng rng = {(uint64_t)(31 + c)};
        otf_psd_options o;
        otf_psd_result r, none;
        otf_test_diode_trace(x, n, fc, D, fs, f_diode, alpha, 16, 0.0, 0.0, &rng);
        for (i = 0; i < n; ++i) x[i] /= rd_um_per_V;
        OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
        o.radius_um = r_um;
        o.units = OTF_PSD_UNITS_VOLTS;
        o.detector = OTF_PSD_DETECTOR_DIODE;
        r = psd(x, n, fs, &o);
        ck_assert_msg(r.is_calibration == 1, "case %d: quality %d, chi2/dof %g", c, r.quality, r.chi2_per_dof);
        ck_assert_msg(fabs(r.stiffness_pN_per_um / kappa - 1) < 0.02 &&
                          fabs(r.stiffness_pN_per_um - kappa) < 3 * r.stiffness_err_pN_per_um,
                      "case %d: kappa %g +- %g", c, r.stiffness_pN_per_um, r.stiffness_err_pN_per_um);
        ck_assert_msg(fabs(r.corner_frequency_hz / fc - 1) < 0.02 &&
                          fabs(r.corner_frequency_hz - fc) < 3 * r.corner_frequency_err_hz,
                      "case %d: f_c %g +- %g, truth %g", c, r.corner_frequency_hz, r.corner_frequency_err_hz, fc);
        ck_assert_msg(fabs(r.displacement_sensitivity_um_per_V / rd_um_per_V - 1) < 0.02 &&
                          fabs(r.displacement_sensitivity_um_per_V - rd_um_per_V) <
                              3 * r.displacement_sensitivity_err_um_per_V,
                      "case %d: Rd %g +- %g", c, r.displacement_sensitivity_um_per_V,
                      r.displacement_sensitivity_err_um_per_V);
        ck_assert_double_eq_tol(r.force_sensitivity_pN_per_V,
                                r.displacement_sensitivity_um_per_V * r.stiffness_pN_per_um, 1e-9);
        ck_assert_msg(fabs(r.diode_frequency_hz / f_diode - 1) < 4 * r.diode_frequency_err_hz / f_diode + 0.02,
                      "case %d: f_diode %g +- %g", c, r.diode_frequency_hz, r.diode_frequency_err_hz);
        ck_assert_msg(fabs(r.diode_alpha - alpha) < 4 * r.diode_alpha_err + 0.01, "case %d: alpha %g +- %g", c,
                      r.diode_alpha, r.diode_alpha_err);
        ck_assert(r.backing_percent > 0.1 && r.chi2_per_dof > 0.8 && r.chi2_per_dof < 1.2);
        ck_assert(r.fit_max_hz < fs / 2 && r.fit_min_hz > 0);
        /* the same trace without the diode model: flagged */
        o.detector = OTF_PSD_DETECTOR_NONE;
        none = psd(x, n, fs, &o);
        ck_assert_msg(none.quality & OTF_PSD_LOW_BACKING, "case %d: backing %g", c, none.backing_percent);
        ck_assert(fabs(none.stiffness_pN_per_um / kappa - 1) > 0.05);
        /* fixed at the truth (a previous calibration): the same answer, no diode errors */
        o.detector = OTF_PSD_DETECTOR_DIODE;
        o.diode_frequency_hz = f_diode;
        o.diode_alpha = alpha;
        o.diode_alpha_fixed = 1;
        r = psd(x, n, fs, &o);
        ck_assert_msg(r.is_calibration == 1 && fabs(r.stiffness_pN_per_um / kappa - 1) < 0.02,
                      "fixed diode: kappa %g", r.stiffness_pN_per_um);
        ck_assert(r.diode_frequency_err_hz == 0 && r.diode_alpha_err == 0);
    }
    free(x);
}
END_TEST

/* Nonsense is no calibration: white noise (f_c runs past Nyquist) and a single spike. */
START_TEST(psd_gates) {
    const size_t n = 1u << 16;
    double *x = malloc(n * sizeof *x);
    otf_test_rng rng = {41};
    otf_psd_options o;
    otf_psd_result r;
    size_t i;
    ck_assert_ptr_nonnull(x);
    for (i = 0; i < n; ++i) x[i] = 0.01 * otf_test_normal(&rng);
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    r = psd(x, n, 1000.0, &o);
    ck_assert_int_eq(r.is_calibration, 0);
    ck_assert(r.quality & (OTF_PSD_CORNER_OUTSIDE_BAND | OTF_PSD_CORNER_UNDETERMINED));
    for (i = 0; i < n; ++i) x[i] = 0.0;
    x[n / 2] = 1.0;
    r = psd(x, n, 1000.0, &o);
    ck_assert_int_eq(r.is_calibration, 0);
    /* a plausible OU trace with the wrong radius: D off by more than 20 %, a warning only */
    otf_test_ou_trace(x, n, 50.0, otf_test_kT(20.0) / bulk_gamma(1.75), 1000.0, 0.0, 1, &rng);
    o.radius_um = 1.2;
    r = psd(x, n, 1000.0, &o);
    ck_assert(r.quality & OTF_PSD_DIFFUSION_OFF);
    ck_assert_int_eq(r.is_calibration, 1);
    /* nm: the same fit in um */
    o.radius_um = 1.75;
    {
        otf_psd_result um = psd(x, n, 1000.0, &o), nm;
        for (i = 0; i < n; ++i) x[i] *= 1000.0;
        o.units = OTF_PSD_UNITS_NM;
        nm = psd(x, n, 1000.0, &o);
        ck_assert_double_eq_tol(nm.stiffness_pN_per_um / um.stiffness_pN_per_um, 1.0, 1e-6);
        ck_assert_double_eq_tol(nm.diffusion_um2_per_s / um.diffusion_um2_per_s, 1.0, 1e-6);
    }
    /* a given viscosity replaces water's */
    o.viscosity_pa_s = 2e-3;
    r = psd(x, n, 1000.0, &o);
    ck_assert_double_eq_tol(r.viscosity_pa_s, 2e-3, 1e-15);
    free(x);
}
END_TEST

/* Active calibration (Tolic-Norrelykke et al. 2006) of a photodiode trace in volts while
 * the stage drives the trap at 32 Hz with 150 nm: told a radius and a viscosity 20 % wrong,
 * Rd still comes back within 2 % (kappa and gamma within 3 SE), from the drive numbers or a
 * stage trace alone. */
START_TEST(psd_active_calibration) {
    const size_t n = 1u << 20;
    const double fs = 50000, kappa = 100.0, r_um = 0.5, rd_um_per_V = 0.8, f_d = 32, a_um = 0.15;
    double *x = malloc(n * sizeof *x), *stage = malloc(n * sizeof *stage), gamma = bulk_gamma(r_um);
    const double fc = kappa / (2 * 3.14159265358979 * gamma), D = otf_test_kT(20.0) / gamma;
    const double response = a_um * f_d / sqrt(fc * fc + f_d * f_d);
    otf_test_rng rng = {51};
    otf_psd_options o;
    otf_psd_drive drive;
    otf_psd_result r;
    size_t i;
    ck_assert_ptr_nonnull(x);
    ck_assert_ptr_nonnull(stage);
    otf_test_diode_trace(x, n, fc, D, fs, 8000, 0.4, 16, f_d, response, &rng);
    for (i = 0; i < n; ++i) {
        x[i] /= rd_um_per_V;
        stage[i] = 40.0 + a_um * sin(2 * 3.14159265358979 * f_d * (double)(i + 1) / fs);
    }
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    o.radius_um = 0.8 * r_um;
    o.viscosity_pa_s = 1.2e-3;
    o.units = OTF_PSD_UNITS_VOLTS;
    o.detector = OTF_PSD_DETECTOR_DIODE;
    OTF_ASSERT_OK(otf_psd_drive_init(&drive, sizeof drive));
    drive.frequency_hz = f_d;
    drive.amplitude_um = a_um;
    memset(&r, 0, sizeof r);
    r.struct_size = sizeof r;
    OTF_ASSERT_OK(otf_psd_calibrate_active(&r, &o, &drive, x, NULL, n, fs));
    ck_assert_int_eq(r.active, 1);
    ck_assert_msg(r.is_calibration == 1, "quality %d", r.quality);
    ck_assert_msg(fabs(r.displacement_sensitivity_um_per_V / rd_um_per_V - 1) < 0.02, "Rd %g +- %g",
                  r.displacement_sensitivity_um_per_V, r.displacement_sensitivity_err_um_per_V);
    /* kappa = 2 pi f_c kT / (Rd^2 D_V) carries twice Rd's error: within 3 SE (about 2 %) */
    ck_assert_msg(fabs(r.stiffness_pN_per_um - kappa) < 3 * r.stiffness_err_pN_per_um &&
                      r.stiffness_err_pN_per_um < 0.03 * kappa,
                  "kappa %g +- %g", r.stiffness_pN_per_um, r.stiffness_err_pN_per_um);
    ck_assert_msg(fabs(r.drag_pN_s_per_um / gamma - 1) < 0.07, "gamma %g, truth %g", r.drag_pN_s_per_um, gamma);
    ck_assert(fabs(r.displacement_sensitivity_um_per_V - rd_um_per_V) < 3 * r.displacement_sensitivity_err_um_per_V);
    ck_assert_double_eq_tol(r.drive_frequency_hz, f_d, 1e-12);
    ck_assert(r.drive_power > 0);
    /* the drive from the stage trace */
    drive.frequency_hz = drive.amplitude_um = 0;
    OTF_ASSERT_OK(otf_psd_calibrate_active(&r, &o, &drive, x, stage, n, fs));
    ck_assert_msg(fabs(r.drive_frequency_hz / f_d - 1) < 1e-4, "f_d %g", r.drive_frequency_hz);
    ck_assert_msg(fabs(r.drive_amplitude_um / a_um - 1) < 1e-3, "A %g", r.drive_amplitude_um);
    ck_assert_msg(fabs(r.displacement_sensitivity_um_per_V / rd_um_per_V - 1) < 0.02, "Rd from stage %g",
                  r.displacement_sensitivity_um_per_V);
    /* passive on the same (wrong) radius and viscosity is off by about 20 % */
    r = psd(x, n, fs, &o);
    ck_assert(fabs(r.displacement_sensitivity_um_per_V / rd_um_per_V - 1) > 0.05);
    /* no stage and no drive numbers; no spike */
    drive.frequency_hz = drive.amplitude_um = 0;
    OTF_ASSERT_FAILS(otf_psd_calibrate_active(&r, &o, &drive, x, NULL, n, fs), OTF_E_NULL, "stage_um");
    drive.frequency_hz = 411;
    drive.amplitude_um = 1e-6;
    OTF_ASSERT_FAILS(otf_psd_calibrate_active(&r, &o, &drive, x, NULL, n, fs), OTF_E_DOMAIN, "stand out");
    free(x);
    free(stage);
}
END_TEST

START_TEST(psd_spectrum_for_plots) {
    const size_t n = 8192;
    double *x = malloc(n * sizeof *x), f[200], p[200], m[200];
    size_t count = 0, k;
    otf_test_rng rng = {23};
    otf_psd_options o;
    ck_assert_ptr_nonnull(x);
    otf_test_ou_trace(x, n, 50.0, 0.12, 1000.0, 0.0, 1, &rng);
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    OTF_ASSERT_OK(otf_psd_spectrum(NULL, NULL, NULL, 0, &count, &o, x, n, 1000.0));
    ck_assert_uint_eq(count, 256 / 2 - 1); /* 8192 / 32 blocks = 256 samples a block */
    OTF_ASSERT_FAILS(otf_psd_spectrum(f, p, m, 100, &count, &o, x, n, 1000.0), OTF_E_CAPACITY, "out_frequency_hz");
    OTF_ASSERT_OK(otf_psd_spectrum(f, p, m, 200, &count, &o, x, n, 1000.0));
    for (k = 0; k < count; ++k) {
        ck_assert_double_eq_tol(f[k], (k + 1) * 1000.0 / 256, 1e-9);
        ck_assert(p[k] > 0 && m[k] > 0);
    }
    ck_assert(m[0] > m[count - 1]);
    free(x);
}
END_TEST

START_TEST(psd_bad_input) {
    double x[1024];
    otf_psd_options o;
    otf_psd_result r;
    int i;
    otf_test_rng rng = {24};
    for (i = 0; i < 1024; ++i) x[i] = otf_test_normal(&rng);
    memset(&r, 0, sizeof r);
    r.struct_size = sizeof r;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, NULL, x, 100, 1000.0), OTF_E_DOMAIN, "256");
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, NULL, x, 255, 1000.0), OTF_E_DOMAIN, "at least 256 samples");
    OTF_ASSERT_OK(otf_psd_calibrate(&r, NULL, x, 256, 1000.0)); /* 4 blocks of 64 */
    ck_assert_int_eq(r.block_count, 4);
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, NULL, x, 1024, 0.0), OTF_E_DOMAIN, "sample_rate_hz");
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, NULL, NULL, 1024, 1000.0), OTF_E_NULL, "x_um");
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    o.camera_exposure_s = 0.01;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, &o, x, 1024, 1000.0), OTF_E_DOMAIN, "frame interval");
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    o.height_um = 1.0;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, &o, x, 1024, 1000.0), OTF_E_DOMAIN, "height_um");
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    o.block_length = 512;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, &o, x, 1024, 1000.0), OTF_E_DOMAIN, "block_length may be at most 256");
    o.block_length = 256;
    OTF_ASSERT_OK(otf_psd_calibrate(&r, &o, x, 1024, 1000.0));
    ck_assert_int_eq(r.block_count, 4);
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    o.fit_min_hz = 400;
    o.fit_max_hz = 410;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, &o, x, 1024, 1000.0), OTF_E_DOMAIN, "at least 8");
    x[10] = NAN;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, NULL, x, 1024, 1000.0), OTF_E_INVALID_ARG, "x_um[10]");
    for (i = 0; i < 1024; ++i) x[i] = 0.25;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, NULL, x, 1024, 1000.0), OTF_E_DOMAIN, "constant");
    for (i = 0; i < 1024; ++i) x[i] = 1e-300 * otf_test_normal(&rng);
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, NULL, x, 1024, 1000.0), OTF_E_DOMAIN, "underflows");
    for (i = 0; i < 1024; ++i) x[i] = otf_test_normal(&rng);
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    o.fit_max_hz = 600;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, &o, x, 1024, 1000.0), OTF_E_DOMAIN, "Nyquist");
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    o.detector = 7;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, &o, x, 1024, 1000.0), OTF_E_INVALID_ARG, "detector");
    o.detector = OTF_PSD_DETECTOR_CAMERA;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, &o, x, 1024, 1000.0), OTF_E_DOMAIN, "camera_exposure_s");
    o.detector = OTF_PSD_DETECTOR_DIODE;
    o.diode_alpha_fixed = 1;
    o.diode_alpha = 1.5;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, &o, x, 1024, 1000.0), OTF_E_DOMAIN, "diode_alpha");
    o.diode_alpha = 0.5;
    o.camera_exposure_s = 1e-4;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, &o, x, 1024, 1000.0), OTF_E_DOMAIN, "no exposure");
    OTF_ASSERT_OK(otf_psd_options_init(&o, sizeof o));
    o.units = 3;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&r, &o, x, 1024, 1000.0), OTF_E_INVALID_ARG, "units");
}
END_TEST

/* Option and result structs follow common.h: an older (shorter) struct gets defaults and
 * nothing past it is written; a size inside a field or a newer struct with a non-zero
 * unknown tail is refused. */
typedef struct newer_psd_options {
    otf_psd_options known;
    double future_field;
} newer_psd_options;

START_TEST(struct_size_rules) {
    const size_t n = 4096;
    double *x = malloc(n * sizeof *x);
    otf_test_rng rng = {25};
    otf_psd_options storage[2];
    otf_psd_result results[2];
    newer_psd_options newer;
    otf_escape_options escape[2];
    unsigned char *tail = (unsigned char *)&results[0] + offsetof(otf_psd_result, stiffness_pN_per_um);
    size_t i;
    ck_assert_ptr_nonnull(x);
    otf_test_ou_trace(x, n, 50.0, 0.12, 1000.0, 0.0, 1, &rng);
    /* an older header without block_length */
    memset(storage, 0x7F, sizeof storage);
    OTF_ASSERT_OK(otf_psd_options_init(&storage[0], (uint32_t)offsetof(otf_psd_options, block_length)));
    ck_assert(storage[0].radius_um == 1.75);
    ck_assert_uint_eq(((unsigned char *)&storage[0])[offsetof(otf_psd_options, block_length)], 0x7F);
    /* an older result struct that ends before stiffness_pN_per_um */
    memset(results, 0x7F, sizeof results);
    results[0].struct_size = (uint32_t)offsetof(otf_psd_result, stiffness_pN_per_um);
    OTF_ASSERT_OK(otf_psd_calibrate(&results[0], &storage[0], x, n, 1000.0));
    ck_assert(results[0].corner_frequency_hz > 40 && results[0].corner_frequency_hz < 60);
    for (i = 0; i < sizeof(otf_psd_result) - offsetof(otf_psd_result, stiffness_pN_per_um); ++i)
        ck_assert_uint_eq(tail[i], 0x7F);
    /* sizes that end inside a field */
    OTF_ASSERT_FAILS(otf_psd_options_init(&storage[0], (uint32_t)offsetof(otf_psd_options, radius_um) + 4),
                     OTF_E_STRUCT_SIZE, "struct_size");
    results[0].struct_size = (uint32_t)offsetof(otf_psd_result, stiffness_pN_per_um) + 2;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&results[0], NULL, x, n, 1000.0), OTF_E_STRUCT_SIZE, "struct_size");
    /* a newer header: zero tail accepted, non-zero refused */
    memset(&newer, 0, sizeof newer);
    OTF_ASSERT_OK(otf_psd_options_init(&newer.known, sizeof newer));
    results[0].struct_size = sizeof results[0];
    OTF_ASSERT_OK(otf_psd_calibrate(&results[0], &newer.known, x, n, 1000.0));
    newer.future_field = 1.0;
    OTF_ASSERT_FAILS(otf_psd_calibrate(&results[0], &newer.known, x, n, 1000.0), OTF_E_STRUCT_SIZE,
                     "non-zero fields");
    memset(escape, 0x7F, sizeof escape);
    OTF_ASSERT_OK(otf_escape_options_init(&escape[0], (uint32_t)offsetof(otf_escape_options, display_force_cap_N)));
    ck_assert(escape[0].governor_escape_probability == 0.01);
    ck_assert_uint_eq(((unsigned char *)&escape[0])[offsetof(otf_escape_options, display_force_cap_N)], 0x7F);
    free(x);
}
END_TEST

int main(void) {
    Suite *s = suite_create("calibration");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, escape_recovers_truth);
    tcase_add_test(tc, escape_options_and_censoring);
    tcase_add_test(tc, escape_to_trap_model);
    tcase_add_test(tc, escape_bad_input);
    tcase_add_test(tc, heights_exact_and_noisy);
    tcase_add_test(tc, heights_bad_input);
    tcase_add_test(tc, psd_point_sampled_aliasing);
    tcase_add_test(tc, psd_camera_blur_and_wall);
    tcase_add_test(tc, psd_camera_noise_floor);
    tcase_add_test(tc, psd_hydrodynamic_correction);
    tcase_add_test(tc, psd_diode_filter_volts);
    tcase_add_test(tc, psd_gates);
    tcase_add_test(tc, psd_active_calibration);
    tcase_add_test(tc, psd_spectrum_for_plots);
    tcase_add_test(tc, psd_bad_input);
    tcase_add_test(tc, struct_size_rules);
    suite_add_tcase(s, tc);
    return otf_test_run(s);
}
