/* The haptic API: the sim: backend (scripted and replayed; the simulated operator is
 * tests/drivers/test_sim.c's), openhaptics: against the
 * stand-in libHD the tests build, and haply2diy: against otf-emu. Saturation, limits,
 * every fault (HD error, stalled servo, timeout, garbled and partial replies, unplugging)
 * and the rule that a faulted handle has zero force. */
#include <dlfcn.h>
#include <math.h>
#include <stdlib.h>

#define OTF_TEST_LAST_ERROR otf_drivers_last_error
#include "otf_emu.h"
#include "otf_test.h"
#include "otforce/drivers.h"

static void sleep_s(double s) {
    struct timespec t;
    t.tv_sec = (time_t)s;
    t.tv_nsec = (long)((s - (double)t.tv_sec) * 1e9);
    nanosleep(&t, NULL);
}

static double norm(const double *v) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* Waits, at most 2 s, until the stand-in's force is within 1e-12 of `expected` (the servo
 * thread applies a force on its next tick; a loaded machine may delay it). */
static void force_becomes(void (*read_force)(double *), const double *expected) {
    double f[3], d[3];
    int i;
    for (i = 0; i < 200; ++i) {
        read_force(f);
        d[0] = f[0] - expected[0];
        d[1] = f[1] - expected[1];
        d[2] = f[2] - expected[2];
        if (norm(d) < 1e-12) return;
        sleep_s(0.01);
    }
    ck_abort_msg("the force is (%g, %g, %g), not (%g, %g, %g)", f[0], f[1], f[2], expected[0],
                 expected[1], expected[2]);
}

START_TEST(sim_scripts_limits_and_saturation) {
    otf_haptic *h = NULL;
    double p[3], v[3], sent[3], max_N, damping, stiffness;
    const double big[3] = {30, -40, 0}, small[3] = {0.1, 0.2, -0.3};
    double nan_force[3] = {0, 0, 0};
    int32_t buttons = -1, fault = -1;
    otf_test_rng rng = {11};
    int i;
    OTF_ASSERT_OK(otf_haptic_open(&h, "sim:?script=circle&radius_mm=20&period_s=2", NULL));
    OTF_ASSERT_OK(otf_haptic_limits(&max_N, &damping, &stiffness, h));
    ck_assert_double_eq(max_N, 3.3);      /* Phantom Omni (physics.md section 2) */
    ck_assert_double_eq(damping, 0.005);  /* physics.md section 4: 5 N s/m */
    ck_assert_double_eq(stiffness, 0.7);
    for (i = 0; i < 20; ++i) {
        OTF_ASSERT_OK(otf_haptic_read(p, v, 1, &buttons, h));
        ck_assert_double_eq_tol(norm(p), 20, 1e-9);
        ck_assert_double_eq_tol(norm(v), 20 * 2 * 3.14159265358979 / 2, 1e-6);
        ck_assert_double_eq_tol(p[0] * v[0] + p[1] * v[1], 0, 1e-6); /* tangent */
        ck_assert_int_eq(buttons, 0);
    }
    /* Saturation keeps the direction and caps the magnitude. */
    OTF_ASSERT_OK(otf_haptic_set_force(sent, 1, h, big));
    ck_assert_double_eq_tol(norm(sent), 3.3, 1e-12);
    ck_assert_double_eq_tol(sent[0] / sent[1], -0.75, 1e-12);
    OTF_ASSERT_OK(otf_haptic_set_force(sent, 1, h, small));
    ck_assert_double_eq(sent[2], -0.3);
    for (i = 0; i < 200; ++i) {
        double f[3];
        f[0] = otf_test_uniform(&rng, -10, 10);
        f[1] = otf_test_uniform(&rng, -10, 10);
        f[2] = otf_test_uniform(&rng, -10, 10);
        OTF_ASSERT_OK(otf_haptic_set_force(sent, 1, h, f));
        ck_assert(norm(sent) <= 3.3 + 1e-12);
        ck_assert(norm(f) <= 3.3 || fabs(norm(sent) - 3.3) < 1e-9);
    }
    nan_force[1] = NAN;
    OTF_ASSERT_FAILS(otf_haptic_set_force(sent, 1, h, nan_force), OTF_E_INVALID_ARG, "finite");
    OTF_ASSERT_FAILS(otf_haptic_read(p, v, 0, &buttons, h), OTF_E_CAPACITY, "out_position_mm");
    OTF_ASSERT_FAILS(otf_haptic_read(p, v, 1, NULL, h), OTF_E_NULL, "out_buttons");
    OTF_ASSERT_OK(otf_haptic_fault(&fault, h));
    ck_assert_int_eq(fault, OTF_OK);
    otf_haptic_free(h);
    otf_haptic_free(NULL);
    OTF_ASSERT_FAILS(otf_haptic_open(&h, "phantom:", NULL), OTF_E_INVALID_ARG,
                     "unknown haptic scheme 'phantom:'");
    OTF_ASSERT_FAILS(otf_haptic_open(&h, "sim:?script=square", NULL), OTF_E_INVALID_ARG,
                     "hold or circle");
    OTF_ASSERT_FAILS(otf_haptic_open(&h, "sim:?max_force_N=0", NULL), OTF_E_INVALID_ARG,
                     "max_force_N");
    OTF_ASSERT_FAILS(otf_haptic_open(&h, "sim:?replay=/nonexistent.csv", NULL), OTF_E_INVALID_ARG,
                     "/nonexistent.csv");
    OTF_ASSERT_FAILS(otf_haptic_open(&h, "haply2diy:?device_id=300", NULL), OTF_E_INVALID_ARG,
                     "device_id");
}
END_TEST

START_TEST(sim_replays_a_recorded_trajectory) {
    char path[] = "/tmp/otf-replay-XXXXXX";
    const int fd = mkstemp(path);
    FILE *f = fdopen(fd, "w");
    char uri[128];
    otf_haptic *h = NULL;
    double p[3], v[3];
    int32_t buttons;
    fprintf(f, "t_s,x_mm,y_mm,z_mm,buttons\n0,0,0,0,0\n0.05,5,10,0,1\n");
    fclose(f);
    snprintf(uri, sizeof uri, "sim:?replay=%s&max_force_N=2", path);
    OTF_ASSERT_OK(otf_haptic_open(&h, uri, NULL));
    OTF_ASSERT_OK(otf_haptic_read(p, v, 1, &buttons, h));
    ck_assert(p[0] >= 0 && p[0] <= 5);
    ck_assert_double_eq_tol(p[1], 2 * p[0], 1e-9); /* on the segment */
    if (p[0] < 5) ck_assert_double_eq_tol(v[0], 100, 1e-9);
    sleep_s(0.08);
    OTF_ASSERT_OK(otf_haptic_read(p, v, 1, &buttons, h));
    ck_assert_double_eq(p[0], 5); /* held at the last row */
    ck_assert_double_eq(p[1], 10);
    ck_assert_int_eq(buttons, 1);
    otf_haptic_free(h);
    f = fopen(path, "w");
    fprintf(f, "t,x,y,z\n0,0,0,0\n");
    fclose(f);
    OTF_ASSERT_FAILS(otf_haptic_open(&h, uri, NULL), OTF_E_INVALID_ARG, "header");
    f = fopen(path, "w");
    fprintf(f, "t_s,x_mm,y_mm,z_mm\n0,0,0,0\n0,1,1,1\n");
    fclose(f);
    OTF_ASSERT_FAILS(otf_haptic_open(&h, uri, NULL), OTF_E_INVALID_ARG, "line 3: t_s must increase");
    f = fopen(path, "w");
    fprintf(f, "t_s,x_mm,y_mm,z_mm\n0,0,zz,0\n");
    fclose(f);
    OTF_ASSERT_FAILS(otf_haptic_open(&h, uri, NULL), OTF_E_INVALID_ARG, "line 2");
    unlink(path);
}
END_TEST

/* The stand-in libHD's controls, reached through the same dlopen handle the driver has. */
typedef struct fake_hd {
    void *library;
    void (*force)(double *);
    void (*inject_error)(unsigned int);
    void (*stall)(int);
    void (*garble_position)(int);
    void (*calibration)(unsigned int);
} fake_hd;

static fake_hd fake_hd_open(void) {
    fake_hd hd;
    hd.library = dlopen(FAKE_HD_PATH, RTLD_NOW);
    ck_assert_ptr_nonnull(hd.library);
    *(void **)&hd.force = dlsym(hd.library, "fake_hd_force");
    *(void **)&hd.inject_error = dlsym(hd.library, "fake_hd_inject_error");
    *(void **)&hd.stall = dlsym(hd.library, "fake_hd_stall");
    *(void **)&hd.garble_position = dlsym(hd.library, "fake_hd_garble_position");
    *(void **)&hd.calibration = dlsym(hd.library, "fake_hd_calibration");
    ck_assert(hd.force && hd.inject_error && hd.stall && hd.garble_position && hd.calibration);
    return hd;
}

static otf_haptic *open_openhaptics(const char *name) {
    char uri[512];
    otf_haptic *h = NULL;
    otf_haptic_options opts;
    otf_haptic_options_init(&opts, sizeof opts);
    opts.timeout_s = 0.2;
    snprintf(uri, sizeof uri, "openhaptics:%s?lib=%s", name, FAKE_HD_PATH);
    OTF_ASSERT_OK(otf_haptic_open(&h, uri, &opts));
    return h;
}

START_TEST(openhaptics_reads_and_forces_through_libhd) {
    otf_haptic *h = open_openhaptics("Default%20Device");
    fake_hd hd = fake_hd_open();
    double p[3], v[3], f[3], max_N, damping, stiffness;
    const double force[3] = {0.5, -0.25, 1.0};
    int32_t buttons;
    char uri[512], info[512];
    otf_haptic *other = NULL;
    OTF_ASSERT_OK(otf_haptic_limits(&max_N, &damping, &stiffness, h));
    ck_assert_double_eq(max_N, 3.3);
    ck_assert_double_eq(damping, 0.005);
    sleep_s(0.02);
    OTF_ASSERT_OK(otf_haptic_read(p, v, 1, &buttons, h));
    ck_assert(fabs(p[0]) <= 10);
    ck_assert_double_eq(p[1], 20);
    ck_assert_double_eq(p[2], -5);
    ck_assert(fabs(v[0]) <= 10);
    ck_assert_int_eq(buttons, 2);
    OTF_ASSERT_OK(otf_haptic_set_force(NULL, 0, h, force));
    force_becomes(hd.force, force);
    ck_assert_int_gt(otf_haptic_device_info_copy(info, sizeof info, h), 0);
    ck_assert_ptr_nonnull(strstr(info, "model=PHANToM Omni\n"));
    ck_assert_ptr_nonnull(strstr(info, "calibration=ok\n"));
    otf_haptic_free(h);
    hd.force(f);
    ck_assert_double_eq(norm(f), 0); /* closing leaves no force (it waits for the servo) */
    snprintf(uri, sizeof uri, "openhaptics:Right%%20Arm?lib=%s", FAKE_HD_PATH);
    OTF_ASSERT_FAILS(otf_haptic_open(&other, uri, NULL), OTF_E_IO, "hdInitDevice('Right Arm')");
    OTF_ASSERT_FAILS(otf_haptic_open(&other, "openhaptics:?lib=/nonexistent/libHD.so", NULL),
                     OTF_E_IO, "install OpenHaptics");
    dlclose(hd.library);
}
END_TEST

/* Calibration (openhaptics.md O10): a device that needs an update gets it from the servo
 * loop; one that needs the stylus in its inkwell is refused at open, with that message. */
START_TEST(openhaptics_calibration) {
    fake_hd hd = fake_hd_open();
    otf_haptic *h = NULL;
    char uri[512];
    otf_haptic_options opts;
    otf_haptic_options_init(&opts, sizeof opts);
    opts.timeout_s = 0.2;
    snprintf(uri, sizeof uri, "openhaptics:?lib=%s", FAKE_HD_PATH);
    hd.calibration(0x5002); /* HD_CALIBRATION_NEEDS_MANUAL_INPUT */
    OTF_ASSERT_FAILS(otf_haptic_open(&h, uri, &opts), OTF_E_DEVICE, "inkwell");
    ck_assert_ptr_null(h);
    hd.calibration(0x5001); /* HD_CALIBRATION_NEEDS_UPDATE: the servo loop updates it */
    OTF_ASSERT_OK(otf_haptic_open(&h, uri, &opts));
    otf_haptic_free(h);
    hd.calibration(0x5000);
    dlclose(hd.library);
}
END_TEST

START_TEST(openhaptics_faults_zero_the_force) {
    otf_haptic *h = open_openhaptics("");
    fake_hd hd = fake_hd_open();
    double p[3], v[3];
    const double force[3] = {1, 1, 1}, zero[3] = {0, 0, 0};
    int32_t buttons, fault;
    int i, status;
    /* An HD error in the servo loop. */
    OTF_ASSERT_OK(otf_haptic_set_force(NULL, 0, h, force));
    force_becomes(hd.force, force);
    hd.inject_error(0x0201);
    for (i = 0; i < 200 && otf_haptic_read(p, v, 1, &buttons, h) == OTF_OK; ++i) sleep_s(0.01);
    ck_assert_int_eq(otf_haptic_fault(&fault, h), OTF_OK);
    ck_assert_int_eq(fault, OTF_E_DEVICE);
    ck_assert_ptr_nonnull(strstr(otf_drivers_last_error(), "HD error 0x0201"));
    force_becomes(hd.force, zero);
    OTF_ASSERT_FAILS(otf_haptic_set_force(NULL, 0, h, force), OTF_E_FAULTED, "force is zero");
    OTF_ASSERT_OK(otf_haptic_fault(&fault, h));
    ck_assert_int_eq(fault, OTF_E_DEVICE);
    otf_haptic_free(h);
    /* A servo loop that stops ticking. */
    h = open_openhaptics("");
    OTF_ASSERT_OK(otf_haptic_set_force(NULL, 0, h, force));
    force_becomes(hd.force, force);
    hd.stall(1);
    sleep_s(0.25);
    OTF_ASSERT_FAILS(otf_haptic_read(p, v, 1, &buttons, h), OTF_E_STALLED, "servo loop");
    hd.stall(0);
    force_becomes(hd.force, zero);
    otf_haptic_free(h);
    /* A reading that is not a number never reaches the caller as a position. */
    h = open_openhaptics("");
    OTF_ASSERT_OK(otf_haptic_set_force(NULL, 0, h, force));
    force_becomes(hd.force, force);
    hd.garble_position(1);
    for (i = 0; i < 200 && (status = otf_haptic_read(p, v, 1, &buttons, h)) == OTF_OK; ++i)
        sleep_s(0.01);
    ck_assert_int_eq(status, OTF_E_PROTOCOL);
    ck_assert_ptr_nonnull(strstr(otf_drivers_last_error(), "not a finite number"));
    hd.garble_position(0);
    force_becomes(hd.force, zero);
    OTF_ASSERT_FAILS(otf_haptic_read(p, v, 1, &buttons, h), OTF_E_FAULTED, "force is zero");
    otf_haptic_free(h);
    dlclose(hd.library);
}
END_TEST

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static otf_haptic *open_haply_with(const char *uri, double timeout_s) {
    otf_haptic *h = NULL;
    otf_haptic_options opts;
    otf_haptic_options_init(&opts, sizeof opts);
    opts.timeout_s = timeout_s;
    OTF_ASSERT_OK(otf_haptic_open(&h, uri, &opts));
    return h;
}

static otf_haptic *open_haply(const otf_emu *emu) { return open_haply_with(emu->uri, 0.5); }

/* Reads until axis `axis` has moved more than `by` mm from `from` (the I/O thread applies a
 * force on its next exchange), at most 1 s. */
static void moves_along(otf_haptic *h, const double *from, int axis, double by) {
    double p[3], v[3];
    int32_t buttons;
    int i;
    for (i = 0; i < 1000; ++i) {
        OTF_ASSERT_OK(otf_haptic_read(p, v, 1, &buttons, h));
        if (p[axis] - from[axis] > by) return;
        sleep_s(0.001);
    }
    ck_abort_msg("pushed along axis %d, moved %g mm", axis, p[axis] - from[axis]);
}

/* The emulated joints yield to the torques sent: a force the driver commands moves the
 * end effector along it, which checks the kinematics, the Jacobian and the framing. */
START_TEST(haply_force_moves_the_end_effector_its_way) {
    otf_emu emu;
    otf_haptic *h;
    double rest[3], v[3];
    const double push_x[3] = {1, 0, 0}, push_y[3] = {0, 1, 0};
    int32_t buttons;
    char info[1024];
    otf_emu_start(&emu, "haply2diy", "", NULL);
    h = open_haply(&emu);
    OTF_ASSERT_OK(otf_haptic_read(rest, v, 1, &buttons, h));
    /* Joints at 150 and 30 degrees, motors 38 mm apart (hardware 3, haply-2diy.md HM2):
     * the pose is symmetric about x = 19 mm. */
    ck_assert_double_eq_tol(rest[0], 19, 1e-3);
    ck_assert(rest[1] > 50 && rest[1] < 150);
    ck_assert_double_eq(rest[2], 0);
    OTF_ASSERT_OK(otf_haptic_set_force(NULL, 0, h, push_x));
    moves_along(h, rest, 0, 0.1);
    OTF_ASSERT_OK(otf_haptic_set_force(NULL, 0, h, push_y));
    moves_along(h, rest, 1, 0.1);
    ck_assert_int_gt(otf_haptic_device_info_copy(info, sizeof info, h), 0);
    ck_assert_ptr_nonnull(strstr(info, "hardware_version=3\n"));
    ck_assert_ptr_nonnull(strstr(info, "setup_frame=01 05 03 01 01 03 01 01 00 00 00 00 40 41"));
    otf_haptic_free(h);
    otf_emu_stop(&emu);
    /* Hardware version 2: the motors share an axis (d = 0). */
    otf_emu_start(&emu, "haply2diy", "?hardware=2", NULL);
    h = open_haply(&emu);
    OTF_ASSERT_OK(otf_haptic_read(rest, v, 1, &buttons, h));
    ck_assert_double_eq_tol(rest[0], 0, 1e-3);
    otf_haptic_free(h);
    otf_emu_stop(&emu);
}
END_TEST

/* Reads until a call fails (the I/O thread found the fault), at most 3 s; returns its status. */
static int first_failure(otf_haptic *h) {
    double p[3], v[3];
    int32_t buttons;
    int status = OTF_OK, i;
    for (i = 0; i < 3000 && (status = otf_haptic_read(p, v, 1, &buttons, h)) == OTF_OK; ++i)
        sleep_s(0.001);
    return status;
}

/* Reset, set-up, two exchanges at open: faults start at the fifth frame. The first call
 * after the I/O thread's fault returns the fault's status, every later one OTF_E_FAULTED.
 * The fault may come before the first set_force (a slow, e.g. sanitizer, build): then that
 * call is the first. */
static void haply_fault(const char *option, int status, const char *fragment) {
    otf_emu emu;
    const char *args[] = {option, "4", NULL};
    otf_haptic *h;
    double p[3], v[3];
    const double force[3] = {0.5, 0, 0};
    int32_t buttons, fault;
    int first;
    otf_emu_start(&emu, "haply2diy", "", args);
    h = open_haply(&emu);
    first = otf_haptic_set_force(NULL, 0, h, force);
    if (first == OTF_OK) first = first_failure(h);
    ck_assert_int_eq(first, status);
    ck_assert_ptr_nonnull(strstr(otf_drivers_last_error(), fragment));
    OTF_ASSERT_OK(otf_haptic_fault(&fault, h));
    ck_assert_int_eq(fault, status);
    OTF_ASSERT_FAILS(otf_haptic_read(p, v, 1, &buttons, h), OTF_E_FAULTED, "force is zero");
    OTF_ASSERT_FAILS(otf_haptic_set_force(NULL, 0, h, force), OTF_E_FAULTED, "force is zero");
    otf_haptic_free(h);
    otf_emu_stop(&emu);
}

START_TEST(haply_faults) {
    haply_fault("--garble-after", OTF_E_PROTOCOL, "garbled reply");
    haply_fault("--drop-after", OTF_E_PROTOCOL, "partial reply");
    haply_fault("--stall-after", OTF_E_TIMEOUT, "no reply");
    haply_fault("--disconnect-after", OTF_E_DISCONNECTED, "disconnected");
}
END_TEST

/* A board that stops answering is found one timeout after its last reply (issue 18: it
 * took three). The open takes four frames; the fifth goes unanswered. */
START_TEST(haply_stall_is_found_within_one_timeout) {
    otf_emu emu;
    const char *args[] = {"--stall-after", "4", NULL};
    const double timeout_s = 0.3;
    otf_haptic *h;
    double opened, found;
    otf_emu_start(&emu, "haply2diy", "", args);
    h = open_haply_with(emu.uri, timeout_s);
    opened = now_s();
    ck_assert_int_eq(first_failure(h), OTF_E_TIMEOUT);
    found = now_s() - opened;
    ck_assert_msg(found >= 0.9 * timeout_s && found < 1.6 * timeout_s,
                  "the stall was found %.3f s after the last reply; the timeout is %.3f s", found,
                  timeout_s);
    otf_haptic_free(h);
    otf_emu_stop(&emu);
}
END_TEST

/* The caller's 1 kHz tick never waits for the serial link: against a board that takes 20 ms
 * to answer each frame, the calls stay in microseconds and the loop keeps its rate; with the
 * board at full speed, the samples follow the forces. The loop runs on an absolute 1 ms
 * schedule, so a loaded machine delays ticks but does not lose them, and call times are
 * judged by their 90th percentile (a blocking call would take 20 ms every time); the
 * device's own rate depends on the I/O thread being scheduled, so its floor is loose here
 * and measured by otf-bench-drivers. */
static int by_value(const void *a, const void *b) {
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void loop_1khz(otf_haptic *h, double seconds, long *ticks, double *p90_call_s,
                      long *new_samples) {
    static double call_s[4000];
    const double start = now_s();
    double next = start, last_x = NAN;
    *ticks = 0;
    *new_samples = 0;
    while (now_s() - start < seconds && *ticks < 4000) {
        double p[3], v[3], t0;
        const double force[3] = {(*ticks % 2) ? 1.0 : -1.0, 0, 0};
        int32_t buttons;
        t0 = now_s();
        OTF_ASSERT_OK(otf_haptic_set_force(NULL, 0, h, force));
        OTF_ASSERT_OK(otf_haptic_read(p, v, 1, &buttons, h));
        call_s[*ticks] = now_s() - t0;
        if (p[0] != last_x) ++*new_samples;
        last_x = p[0];
        ++*ticks;
        next += 0.001;
        if (next > now_s()) sleep_s(next - now_s());
    }
    qsort(call_s, (size_t)*ticks, sizeof call_s[0], by_value);
    *p90_call_s = call_s[*ticks * 9 / 10];
}

START_TEST(haply_loop_keeps_1khz) {
    otf_emu emu;
    const char *slow[] = {"--latency-ms", "20", NULL};
    otf_haptic *h;
    long ticks, new_samples;
    double p90_s;
    otf_emu_start(&emu, "haply2diy", "", slow);
    h = open_haply(&emu);
    loop_1khz(h, 0.5, &ticks, &p90_s, &new_samples);
    ck_assert_msg(p90_s < 0.001, "90%% of calls took up to %.2f ms with a 20 ms device", 1e3 * p90_s);
    ck_assert_msg(ticks >= 450, "%ld ticks in 0.5 s with a 20 ms device", ticks);
    ck_assert_msg(new_samples <= 40, "%ld samples in 0.5 s from a 20 ms device", new_samples);
    otf_haptic_free(h);
    otf_emu_stop(&emu);
    otf_emu_start(&emu, "haply2diy", "", NULL);
    h = open_haply(&emu);
    loop_1khz(h, 1.0, &ticks, &p90_s, &new_samples);
    ck_assert_msg(ticks >= 950, "%ld ticks in 1 s", ticks);
    ck_assert_msg(p90_s < 0.001, "90%% of calls took up to %.2f ms", 1e3 * p90_s);
    ck_assert_msg(new_samples >= 0.3 * ticks, "%ld new samples in %ld ticks", new_samples, ticks);
    otf_haptic_free(h);
    otf_emu_stop(&emu);
}
END_TEST

/* No URI lifts a limit above the device's specification (CHAI3D's Haply device: 5 N,
 * 0.002 N s/mm, 0.3 N/mm; haply-2diy.md HM6); lower limits are taken. */
START_TEST(haply_limits_cannot_be_raised) {
    otf_haptic *h = NULL;
    otf_emu emu;
    double max_N, damping, stiffness;
    OTF_ASSERT_FAILS(otf_haptic_open(&h, "haply2diy:///dev/ttyACM0?max_force_N=1e308", NULL),
                     OTF_E_INVALID_ARG, "max_force_N 1e+308 exceeds the device's specified 5 N");
    ck_assert_ptr_nonnull(strstr(otf_drivers_last_error(), "HM6"));
    OTF_ASSERT_FAILS(otf_haptic_open(&h, "haply2diy:///dev/ttyACM0?max_force_N=5.5", NULL),
                     OTF_E_INVALID_ARG, "max_force_N 5.5 exceeds");
    OTF_ASSERT_FAILS(otf_haptic_open(&h, "haply2diy:///dev/ttyACM0?damping_N_s_per_mm=1", NULL),
                     OTF_E_INVALID_ARG, "damping_N_s_per_mm 1 exceeds");
    OTF_ASSERT_FAILS(otf_haptic_open(&h, "haply2diy:///dev/ttyACM0?stiffness_N_per_mm=0.31", NULL),
                     OTF_E_INVALID_ARG, "stiffness_N_per_mm 0.31 exceeds");
    OTF_ASSERT_FAILS(otf_haptic_open(&h, "haply2diy:///dev/ttyACM0?hardware=4", NULL),
                     OTF_E_INVALID_ARG, "hardware must be 2 or 3");
    ck_assert_ptr_null(h);
    otf_emu_start(&emu, "haply2diy", "?max_force_N=1.5&stiffness_N_per_mm=0.1", NULL);
    h = open_haply(&emu);
    OTF_ASSERT_OK(otf_haptic_limits(&max_N, &damping, &stiffness, h));
    ck_assert_double_eq(max_N, 1.5);
    ck_assert_double_eq(damping, 0.002);
    ck_assert_double_eq(stiffness, 0.1);
    otf_haptic_free(h);
    otf_emu_stop(&emu);
}
END_TEST

/* A force far too large to represent its magnitude still saturates along its direction
 * (issue 18: (1e308, -1e308, 0) was sent as zero). */
START_TEST(huge_forces_saturate_in_their_direction) {
    otf_emu emu;
    otf_haptic *h = NULL;
    double sent[3];
    const double huge[3] = {1e308, -1e308, 0}, tiny[3] = {5e-324, 0, -5e-324};
    const double r2 = sqrt(2.0);
    OTF_ASSERT_OK(otf_haptic_open(&h, "sim:", NULL));
    OTF_ASSERT_OK(otf_haptic_set_force(sent, 1, h, huge));
    ck_assert_double_eq_tol(sent[0], 3.3 / r2, 1e-12);
    ck_assert_double_eq_tol(sent[1], -3.3 / r2, 1e-12);
    ck_assert_double_eq(sent[2], 0);
    OTF_ASSERT_OK(otf_haptic_set_force(sent, 1, h, tiny));
    ck_assert_double_eq(sent[0], 5e-324);
    ck_assert_double_eq(sent[2], -5e-324);
    otf_haptic_free(h);
    otf_emu_start(&emu, "haply2diy", "", NULL);
    h = open_haply(&emu);
    OTF_ASSERT_OK(otf_haptic_set_force(sent, 1, h, huge));
    ck_assert_double_eq_tol(sent[0], 2 / r2, 1e-12);
    ck_assert_double_eq_tol(sent[1], -2 / r2, 1e-12);
    otf_haptic_free(h);
    otf_emu_stop(&emu);
}
END_TEST

/* trace=FILE records the Haply session; replay:FILE plays it back through the I/O thread
 * until the recording ends, which is a vanished device. */
START_TEST(haply_trace_replays) {
    otf_emu emu;
    char trace[96], params[320], replay[128];
    otf_haptic *h;
    otf_emu_start(&emu, "haply2diy", "", NULL);
    snprintf(trace, sizeof trace, "/tmp/otf-trace-%d-haply", (int)getpid());
    snprintf(params, sizeof params, "%s?trace=%s", emu.uri, trace);
    h = open_haply_with(params, 0.5);
    sleep_s(0.05);
    otf_haptic_free(h);
    otf_emu_stop(&emu);
    snprintf(replay, sizeof replay, "replay:%s", trace);
    h = open_haply_with(replay, 0.5);
    ck_assert_int_eq(first_failure(h), OTF_E_DISCONNECTED);
    ck_assert_ptr_nonnull(strstr(otf_drivers_last_error(), "the trace ends here"));
    otf_haptic_free(h);
    unlink(trace);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("haptic");
    TCase *tc = tcase_create("haptic");
    tcase_set_timeout(tc, 30);
    tcase_add_test(tc, sim_scripts_limits_and_saturation);
    tcase_add_test(tc, sim_replays_a_recorded_trajectory);
    tcase_add_test(tc, openhaptics_reads_and_forces_through_libhd);
    tcase_add_test(tc, openhaptics_faults_zero_the_force);
    tcase_add_test(tc, openhaptics_calibration);
    tcase_add_test(tc, haply_force_moves_the_end_effector_its_way);
    tcase_add_test(tc, haply_faults);
    tcase_add_test(tc, haply_stall_is_found_within_one_timeout);
    tcase_add_test(tc, haply_loop_keeps_1khz);
    tcase_add_test(tc, haply_limits_cannot_be_raised);
    tcase_add_test(tc, huge_forces_saturate_in_their_direction);
    tcase_add_test(tc, haply_trace_replays);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
