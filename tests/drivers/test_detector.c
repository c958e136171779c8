/* The position detector: comedi: against the stand-in libcomedi the tests build (the
 * calls of docs/protocols/comedi.md, answering as the kernel's comedi_test driver would:
 * this machine's kernel has no comedi modules), sim: against the simulated world's true
 * bead offset, replay: of recorded traces, and the volts -> um conversion. Every refusal
 * of a bad URI, channel list, subdevice, file or value, and every fault. */
#include <dlfcn.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#define OTF_TEST_LAST_ERROR otf_drivers_last_error
#include "otf_clock.h"
#include "otf_test.h"
#include "otforce/drivers.h"

static otf_detector_sample sample_info(void) {
    otf_detector_sample s;
    memset(&s, 0, sizeof s);
    s.struct_size = sizeof s;
    return s;
}

/* The stand-in's controls, through the same dlopen handle the driver gets. */
typedef struct fake_comedi {
    void *library;
    void (*set_raw)(unsigned, unsigned);
    void (*fail_after)(long);
    void (*hang_after)(long, unsigned);
    long (*reads)(void);
    unsigned (*last_delay_ns)(void);
    const char *(*calls)(void);
    void (*clear_calls)(void);
} fake_comedi;

static fake_comedi load_fake(void) {
    fake_comedi f;
    f.library = dlopen(FAKE_COMEDI_PATH, RTLD_NOW);
    ck_assert_ptr_nonnull(f.library);
    *(void **)&f.set_raw = dlsym(f.library, "fake_comedi_set_raw");
    *(void **)&f.fail_after = dlsym(f.library, "fake_comedi_fail_after");
    *(void **)&f.hang_after = dlsym(f.library, "fake_comedi_hang_after");
    *(void **)&f.reads = dlsym(f.library, "fake_comedi_reads");
    *(void **)&f.last_delay_ns = dlsym(f.library, "fake_comedi_last_delay_ns");
    *(void **)&f.calls = dlsym(f.library, "fake_comedi_calls");
    *(void **)&f.clear_calls = dlsym(f.library, "fake_comedi_clear_calls");
    ck_assert(f.set_raw != NULL && f.fail_after != NULL && f.hang_after != NULL && f.reads != NULL &&
              f.last_delay_ns != NULL && f.calls != NULL && f.clear_calls != NULL);
    return f;
}

/* comedi:///dev/comedi0?<query>&lib=<the stand-in> */
static const char *comedi_uri(const char *device, const char *query) {
    static char uri[1024];
    snprintf(uri, sizeof uri, "comedi://%s?%s%slib=%s", device, query, query[0] ? "&" : "", FAKE_COMEDI_PATH);
    return uri;
}

/* comedilib's lib/range.c: raw / maxdata * (max - min) + min. */
static double volts_of(unsigned raw, double min, double max) { return (double)raw / 65535.0 * (max - min) + min; }

START_TEST(comedi_reads_volts_with_comedis_conversion) {
    fake_comedi fake = load_fake();
    otf_detector *d = NULL;
    otf_detector_sample s = sample_info();
    double v[8], lo, hi, before;
    char name[16], info[1024];
    int32_t count = 0;
    int i;
    fake.set_raw(2, 0x8000);
    fake.set_raw(5, 0xC123);
    OTF_ASSERT_OK(otf_detector_open(&d, comedi_uri("/dev/comedi0", "subdevice=0&channels=5,2&names=x,y"), NULL));
    OTF_ASSERT_OK(otf_detector_channel_count(&count, d));
    ck_assert_int_eq(count, 2);
    ck_assert_int_eq(otf_detector_channel_name_copy(name, sizeof name, d, 0), 1);
    ck_assert_str_eq(name, "x");
    otf_detector_channel_name_copy(name, sizeof name, d, 1);
    ck_assert_str_eq(name, "y");
    OTF_ASSERT_OK(otf_detector_channel_range(&lo, &hi, d, 1));
    ck_assert_double_eq(lo, -10);
    ck_assert_double_eq(hi, 10);
    before = otf_test_now_s();
    OTF_ASSERT_OK(otf_detector_read(v, 8, &s, d));
    ck_assert_int_eq(s.channel_count, 2);
    ck_assert_double_eq_tol(v[0], volts_of(0xC123, -10, 10), 1e-12);
    ck_assert_double_eq_tol(v[1], volts_of(0x8000, -10, 10), 1e-12);
    ck_assert_uint_eq(s.saturated, 0);
    /* The newest sample: at most a timeout old, never from the future. */
    ck_assert(s.time_s <= otf_test_now_s() && s.time_s > before - 0.5);
    /* The I/O thread keeps converting at rate_hz (2000 by default). */
    otf_test_sleep_s(0.05);
    OTF_ASSERT_OK(otf_detector_read(v, 8, &s, d));
    ck_assert_uint_gt(s.index, 20);
    ck_assert_uint_gt(s.skipped, 10);
    ck_assert(fake.reads() >= 2 * (long)s.index);
    ck_assert_int_gt(otf_detector_device_info_copy(info, sizeof info, d), 0);
    ck_assert_ptr_nonnull(strstr(info, "driver=comedi_test\n"));
    ck_assert_ptr_nonnull(strstr(info, "channel_x=5 maxdata 65535 range 0 [-10, 10] V\n"));
    ck_assert_uint_eq(fake.last_delay_ns(), 0);
    otf_detector_free(d);
    /* settle_ns: the multiplexer settles before each conversion (comedi_data_read_delayed). */
    OTF_ASSERT_OK(otf_detector_open(&d, comedi_uri("/dev/comedi0", "channels=5,2&settle_ns=20000"), NULL));
    OTF_ASSERT_OK(otf_detector_read(v, 8, &s, d));
    ck_assert_double_eq_tol(v[0], volts_of(0xC123, -10, 10), 1e-12);
    ck_assert_uint_eq(fake.last_delay_ns(), 20000);
    otf_detector_free(d);
    /* Range 1 is +-5 V. */
    OTF_ASSERT_OK(otf_detector_open(&d, comedi_uri("/dev/comedi0", "channels=2&range=1"), NULL));
    OTF_ASSERT_OK(otf_detector_read(v, 1, NULL, d));
    ck_assert_double_eq_tol(v[0], volts_of(0x8000, -5, 5), 1e-12);
    otf_detector_channel_name_copy(name, sizeof name, d, 0);
    ck_assert_str_eq(name, "ai2");
    otf_detector_free(d);
    /* Every raw value through the stand-in's conversion, which is comedilib's. */
    for (i = 1; i < 65535; i += 997) {
        fake.set_raw(0, (unsigned)i);
        OTF_ASSERT_OK(otf_detector_open(&d, comedi_uri("/dev/comedi0", "channels=0"), NULL));
        OTF_ASSERT_OK(otf_detector_read(v, 1, &s, d));
        ck_assert_double_eq_tol(v[0], volts_of((unsigned)i, -10, 10), 1e-12);
        otf_detector_free(d);
    }
}
END_TEST

/* The open makes the calls of docs/protocols/comedi.md in the rows' order: C2 open, C3 the
 * names, C4 the subdevice (found by type without subdevice=), C5 the channel count, C6 each
 * channel's maxdata and range, then the first sample (C7, with comedi_to_phys, C9); C10 at
 * free. */
START_TEST(comedi_calls_follow_the_protocol_page) {
    static const char expected_open[] =
        "comedi_open\ncomedi_get_driver_name\ncomedi_get_board_name\ncomedi_get_n_subdevices\n"
        "comedi_find_subdevice_by_type\ncomedi_get_subdevice_type\ncomedi_get_subdevice_flags\n"
        "comedi_get_n_channels\n"
        "comedi_get_maxdata\ncomedi_get_n_ranges\ncomedi_get_range\n"
        "comedi_get_maxdata\ncomedi_get_n_ranges\ncomedi_get_range\n"
        "comedi_data_read\ncomedi_to_phys\ncomedi_data_read\ncomedi_to_phys\n";
    fake_comedi fake = load_fake();
    otf_detector *d = NULL;
    const char *calls;
    fake.set_raw(0, 0x8000);
    fake.set_raw(1, 0x9000);
    fake.clear_calls();
    OTF_ASSERT_OK(otf_detector_open(&d, comedi_uri("/dev/comedi0", "channels=0,1"), NULL));
    calls = fake.calls();
    ck_assert_msg(strncmp(calls, expected_open, strlen(expected_open)) == 0, "the open called:\n%.600s", calls);
    fake.clear_calls(); /* the I/O thread's reads would fill the log */
    otf_detector_free(d);
    calls = fake.calls();
    ck_assert_msg(strlen(calls) >= 13 && strcmp(calls + strlen(calls) - 13, "comedi_close\n") == 0,
                  "the last call is not comedi_close:\n...%s", calls + (strlen(calls) > 200 ? strlen(calls) - 200 : 0));
    /* With subdevice= the subdevice is not searched for. */
    fake.clear_calls();
    OTF_ASSERT_OK(otf_detector_open(&d, comedi_uri("/dev/comedi0", "subdevice=0&channels=0"), NULL));
    ck_assert_ptr_null(strstr(fake.calls(), "comedi_find_subdevice_by_type"));
    otf_detector_free(d);
}
END_TEST

START_TEST(comedi_flags_the_ends_of_the_range) {
    fake_comedi fake = load_fake();
    otf_detector *d = NULL;
    otf_detector_sample s = sample_info();
    double v[3];
    fake.set_raw(0, 0);
    fake.set_raw(1, 0xFFFF);
    fake.set_raw(3, 0x7FFF);
    OTF_ASSERT_OK(otf_detector_open(&d, comedi_uri("/dev/comedi0", "channels=0,1,3"), NULL));
    OTF_ASSERT_OK(otf_detector_read(v, 3, &s, d));
    /* comedi_to_phys gives NaN there; the driver gives the range's end and says so. */
    ck_assert_double_eq(v[0], -10);
    ck_assert_double_eq(v[1], 10);
    ck_assert_double_eq_tol(v[2], volts_of(0x7FFF, -10, 10), 1e-12);
    ck_assert_uint_eq(s.saturated, 3u);
    otf_detector_free(d);
}
END_TEST

START_TEST(comedi_refuses_bad_channel_lists_and_subdevices) {
    static const struct {
        const char *device, *query;
        int status;
        const char *fragment;
    } cases[] = {
        {"/dev/comedi0", "channels=0,8", OTF_E_INVALID_ARG, "channels 8 does not exist: subdevice 0 has 8 (0 to 7)"},
        {"/dev/comedi0", "channels=1,1", OTF_E_INVALID_ARG, "lists channel 1 twice"},
        {"/dev/comedi0", "channels=", OTF_E_INVALID_ARG, "channels is empty"},
        {"/dev/comedi0", "channels=a,1", OTF_E_INVALID_ARG, "channels 'a' is not a whole number"},
        {"/dev/comedi0", "channels=1.5", OTF_E_INVALID_ARG, "channels '1.5' is not a whole number"},
        {"/dev/comedi0", "channels=-1", OTF_E_INVALID_ARG, "channels '-1' is not a whole number"},
        {"/dev/comedi0", "channels=0,,1", OTF_E_INVALID_ARG, "channels '' is not a whole number"},
        {"/dev/comedi0", "channels=0,1,2,3,4,5,6,7,0", OTF_E_INVALID_ARG, "lists 9; at most 8"},
        {"/dev/comedi0", "subdevice=1", OTF_E_INVALID_ARG, "subdevice 1 of /dev/comedi0 is an analog output subdevice"},
        {"/dev/comedi0", "subdevice=2", OTF_E_INVALID_ARG, "subdevice 2 does not exist: /dev/comedi0 has 2 (0 to 1)"},
        {"/dev/comedi0", "subdevice=x", OTF_E_INVALID_ARG, "subdevice 'x' is not a whole number"},
        {"/dev/comedi0", "range=2", OTF_E_INVALID_ARG, "range 2 does not exist on channel 0: it has 2"},
        {"/dev/comedi0", "aref=diff", OTF_E_INVALID_ARG, "cannot use aref=diff"},
        {"/dev/comedi0", "aref=floating", OTF_E_INVALID_ARG, "aref 'floating' is not one of"},
        {"/dev/comedi0", "rate_hz=0", OTF_E_INVALID_ARG, "rate_hz 0 must be from 1 to 20000"},
        {"/dev/comedi0", "settle_ns=2000000", OTF_E_INVALID_ARG, "settle_ns 2000000 is more than 1 ms"},
        {"/dev/comedi0", "names=x", OTF_E_INVALID_ARG, "names has 1 names for 2 channels"},
        {"/dev/comedi0", "names=x,x", OTF_E_INVALID_ARG, "names must be distinct"},
        {"/dev/comedi0", "chanels=0", OTF_E_INVALID_ARG, "chanels"},
        {"/dev/comedi9", "", OTF_E_INVALID_ARG, "cannot open /dev/comedi9: No such file or directory"},
        {"/dev/comedi-denied", "", OTF_E_IO, "your user needs access to it"},
    };
    size_t i;
    otf_detector *d = (otf_detector *)&i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        OTF_ASSERT_FAILS(otf_detector_open(&d, comedi_uri(cases[i].device, cases[i].query), NULL), cases[i].status,
                         cases[i].fragment);
    }
    OTF_ASSERT_FAILS(otf_detector_open(&d, "comedi:///dev/comedi0?lib=/nonexistent/libcomedi.so.0", NULL), OTF_E_IO,
                     "cannot load /nonexistent/libcomedi.so.0");
    OTF_ASSERT_FAILS(otf_detector_open(&d, "comedi:?lib=x", NULL), OTF_E_INVALID_ARG, "");
    OTF_ASSERT_FAILS(otf_detector_open(&d, "qpd:///dev/comedi0", NULL), OTF_E_INVALID_ARG,
                     "unknown detector scheme 'qpd:'");
}
END_TEST

/* A card that fails mid-run faults the handle: the first read after returns the device's
 * status, every later one OTF_E_FAULTED with the first message. */
START_TEST(comedi_failing_mid_run_faults_the_handle) {
    fake_comedi fake = load_fake();
    otf_detector *d = NULL;
    double v[2];
    char message[512];
    int32_t fault = -1;
    int status = OTF_OK, i;
    OTF_ASSERT_OK(otf_detector_open(&d, comedi_uri("/dev/comedi0", "channels=0,1"), NULL));
    OTF_ASSERT_OK(otf_detector_read(v, 2, NULL, d));
    fake.fail_after(20);
    for (i = 0; i < 400 && status == OTF_OK; ++i) {
        status = otf_detector_read(v, 2, NULL, d);
        otf_test_sleep_s(0.002);
    }
    ck_assert_int_eq(status, OTF_E_DEVICE);
    ck_assert_ptr_nonnull(strstr(otf_drivers_last_error(), "comedi_data_read(/dev/comedi0, subdevice 0, channel"));
    ck_assert_ptr_nonnull(strstr(otf_drivers_last_error(), "Input/output error"));
    OTF_ASSERT_FAILS(otf_detector_read(v, 2, NULL, d), OTF_E_FAULTED, "faulted earlier");
    OTF_ASSERT_OK(otf_detector_fault(&fault, d));
    ck_assert_int_eq(fault, OTF_E_DEVICE);
    ck_assert_int_gt(otf_detector_last_error_copy(message, sizeof message, d), 0);
    ck_assert_ptr_nonnull(strstr(message, "faulted earlier"));
    otf_detector_free(d);
    fake.fail_after(-1);
    /* A card that fails at once is refused at open. */
    fake.fail_after(0);
    OTF_ASSERT_FAILS(otf_detector_open(&d, comedi_uri("/dev/comedi0", ""), NULL), OTF_E_DEVICE, "comedi_data_read");
    fake.fail_after(-1);
}
END_TEST

/* A driver stuck in a conversion: the reads do not wait for it; the sample ages past
 * timeout_s and the handle faults as stalled. */
START_TEST(comedi_stuck_driver_is_a_stall) {
    fake_comedi fake = load_fake();
    otf_detector *d = NULL;
    otf_detector_options o;
    double v[2], start, call, longest = 0;
    int status = OTF_OK;
    OTF_ASSERT_OK(otf_detector_options_init(&o, sizeof o));
    ck_assert_double_eq(o.timeout_s, 0.5);
    o.timeout_s = 0.1;
    OTF_ASSERT_OK(otf_detector_open(&d, comedi_uri("/dev/comedi0", ""), &o));
    fake.hang_after(4, 600);
    start = otf_test_now_s();
    while (status == OTF_OK && otf_test_now_s() - start < 2) {
        call = otf_test_now_s();
        status = otf_detector_read(v, 2, NULL, d);
        call = otf_test_now_s() - call;
        if (call > longest) longest = call;
        otf_test_sleep_s(0.001);
    }
    ck_assert_int_eq(status, OTF_E_STALLED);
    ck_assert_ptr_nonnull(strstr(otf_drivers_last_error(), "the driver is stuck"));
    /* Found a timeout after the last sample, not at the driver's pace. */
    ck_assert_double_lt(otf_test_now_s() - start, 0.4);
    ck_assert_double_lt(longest, 0.05);
    fake.hang_after(-1, 0);
    otf_detector_free(d);
}
END_TEST

/* volts * Rd is the world's true offset of the trapped bead from the beam. */
START_TEST(sim_volts_are_the_true_offset_over_rd) {
    otf_sim_world_options o;
    otf_sim_world *world = NULL;
    otf_detector *d = NULL;
    otf_detector_sample s = sample_info();
    double v[3], bead[3], stage[3], offset[3], rd[3] = {0.4, 0.5, 2.0}, t, lo, hi;
    int32_t id = 0, count = 0;
    int i, k;
    OTF_ASSERT_OK(otf_sim_world_options_init(&o, sizeof o));
    o.clock = OTF_SIM_CLOCK_MANUAL;
    OTF_ASSERT_OK(otf_sim_world_new(&world, "detector-truth", NULL, &o));
    OTF_ASSERT_OK(otf_detector_open(&d, "sim:?world=detector-truth&noise_V=0&axes=3&rd_um_per_V=0.4,0.5,2", NULL));
    OTF_ASSERT_OK(otf_detector_channel_count(&count, d));
    ck_assert_int_eq(count, 3);
    OTF_ASSERT_OK(otf_detector_channel_range(&lo, &hi, d, 2));
    ck_assert_double_eq(hi, 10);
    /* No bead: the detector sees nothing. */
    OTF_ASSERT_OK(otf_detector_read(v, 3, &s, d));
    ck_assert_double_eq(v[0], 0);
    ck_assert_double_eq(v[1], 0);
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    ck_assert_int_eq(id, 2);
    for (i = 0; i < 50; ++i) {
        OTF_ASSERT_OK(otf_sim_world_advance(world, 0.002));
        OTF_ASSERT_OK(otf_detector_read(v, 3, &s, d));
        OTF_ASSERT_OK(otf_sim_world_bead(bead, 1, &id, world));
        OTF_ASSERT_OK(otf_sim_world_stage(stage, 1, world));
        OTF_ASSERT_OK(otf_sim_world_time(&t, world));
        ck_assert_double_eq_tol(s.time_s, t, 0.0005);
        for (k = 0; k < 3; ++k) offset[k] = bead[k] - (o.beam_camera_um[k] - stage[k]);
        for (k = 0; k < 3; ++k) OTF_REQUIRE(fabs(v[k] * rd[k] - offset[k]) < 1e-9, "axis %d: %g V, offset %g um", k, v[k], offset[k]);
    }
    /* The offset call inverts it. */
    OTF_ASSERT_OK(otf_detector_offset_um(offset, 3, v, NULL, rd, 3));
    for (k = 0; k < 3; ++k) ck_assert_double_eq_tol(offset[k], bead[k] - (o.beam_camera_um[k] - stage[k]), 1e-9);
    otf_detector_free(d);
    otf_sim_world_free(world);
}
END_TEST

/* The noise is white, Gaussian and of the stated rms; the range saturates and says so. */
START_TEST(sim_noise_and_saturation) {
    otf_sim_world_options o;
    otf_sim_world *world = NULL;
    otf_detector *d = NULL;
    otf_detector_sample s = sample_info();
    double v[2], sum = 0, sum2 = 0, lag = 0, previous = 0, sd, mean;
    const int n = 4000;
    int i, saturated = 0;
    OTF_ASSERT_OK(otf_sim_world_options_init(&o, sizeof o));
    o.clock = OTF_SIM_CLOCK_MANUAL;
    OTF_ASSERT_OK(otf_sim_world_new(&world, "detector-noise", NULL, &o));
    OTF_ASSERT_OK(otf_detector_open(&d, "sim:?world=detector-noise&noise_V=0.01", NULL));
    for (i = 0; i < n; ++i) {
        OTF_ASSERT_OK(otf_detector_read(v, 2, &s, d));
        sum += v[0];
        sum2 += v[0] * v[0];
        lag += v[0] * previous;
        previous = v[0];
    }
    mean = sum / n;
    sd = sqrt(sum2 / n - mean * mean);
    ck_assert_double_lt(fabs(mean), 5 * 0.01 / sqrt(n));
    ck_assert_double_lt(fabs(sd / 0.01 - 1), 0.05);
    ck_assert_double_lt(fabs(lag / n) / (sd * sd), 0.1); /* white: no lag-1 correlation */
    otf_detector_free(d);
    OTF_ASSERT_OK(otf_detector_open(&d, "sim:?world=detector-noise&noise_V=0.01&range_V=0.005", NULL));
    for (i = 0; i < 200; ++i) {
        OTF_ASSERT_OK(otf_detector_read(v, 2, &s, d));
        OTF_REQUIRE(fabs(v[0]) <= 0.005 && fabs(v[1]) <= 0.005, "%g %g beyond the range", v[0], v[1]);
        if (s.saturated & 1u) {
            ++saturated;
            OTF_REQUIRE(fabs(v[0]) == 0.005, "a saturated channel reads %g", v[0]);
        }
    }
    ck_assert_int_gt(saturated, 40); /* P(|N(0, 0.01)| > 0.005) = 0.62 */
    otf_detector_free(d);
    otf_sim_world_free(world);
}
END_TEST

START_TEST(sim_refuses_bad_keys) {
    static const struct {
        const char *uri, *fragment;
    } cases[] = {
        {"sim:?axes=4", "axes must be 2 or 3"},
        {"sim:?rd_um_per_V=0", "must not be zero"},
        {"sim:?rd_um_per_V=1,2,3", "one value or one per axis (2)"},
        {"sim:?rd_um_per_V=abc", "rd_um_per_V"},
        {"sim:?noise_V=-1", "noise_V must lie in"},
        {"sim:?range_V=0", "range_V must lie in"},
        {"sim:?seed=1.5", "seed must be a whole number"},
        {"sim:?fps=30", "fps"},
        {"sim:/dev/x", "takes no path"},
    };
    size_t i;
    otf_detector *d = NULL;
    for (i = 0; i < sizeof cases / sizeof cases[0]; ++i)
        OTF_ASSERT_FAILS(otf_detector_open(&d, cases[i].uri, NULL), OTF_E_INVALID_ARG, cases[i].fragment);
}
END_TEST

static const char *write_file(const char *tag, const char *text) {
    static char path[128];
    FILE *f;
    snprintf(path, sizeof path, "/tmp/otf-detector-%d-%s.csv", (int)getpid(), tag);
    f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    fputs(text, f);
    fclose(f);
    return path;
}

START_TEST(replay_plays_a_trace_row_by_row) {
    const char *path = write_file("rows", "# recorded by a test\nt_s,x_V,y_V\n0.0,0.1,-0.2\n0.001,0.3,-0.4\n0.002,-1.5,2.5\n");
    char uri[256], name[8];
    otf_detector *d = NULL;
    otf_detector_sample s = sample_info();
    double v[2], first = 0, lo, hi;
    int32_t fault = -1;
    int i;
    snprintf(uri, sizeof uri, "replay:%s?pace=rows", path);
    OTF_ASSERT_OK(otf_detector_open(&d, uri, NULL));
    otf_detector_channel_name_copy(name, sizeof name, d, 1);
    ck_assert_str_eq(name, "y");
    OTF_ASSERT_OK(otf_detector_channel_range(&lo, &hi, d, 0));
    ck_assert_double_eq(lo, -1.5);
    ck_assert_double_eq(hi, 0.3);
    for (i = 0; i < 3; ++i) {
        OTF_ASSERT_OK(otf_detector_read(v, 2, &s, d));
        if (i == 0) first = s.time_s;
        ck_assert_uint_eq(s.index, (uint64_t)i);
        /* time_s is start-of-play on the monotonic clock plus the file's offset, so the
         * difference carries rounding of the clock's magnitude (uptime), not of 1 ms. */
        ck_assert_double_eq_tol(s.time_s - first, 0.001 * i, 1e-12 + 8 * DBL_EPSILON * fabs(first));
    }
    ck_assert_double_eq(v[0], -1.5);
    ck_assert_double_eq(v[1], 2.5);
    OTF_ASSERT_FAILS(otf_detector_read(v, 2, &s, d), OTF_E_END_OF_STREAM, "no more rows (3 played)");
    OTF_ASSERT_OK(otf_detector_fault(&fault, d));
    ck_assert_int_eq(fault, OTF_OK); /* the end of a recording is not a fault */
    otf_detector_free(d);
    unlink(path);
}
END_TEST

START_TEST(replay_in_real_time_skips_what_the_caller_misses) {
    char text[8192], uri[256];
    const char *path;
    size_t used = 0;
    otf_detector *d = NULL;
    otf_detector_sample s = sample_info();
    double v[1];
    int i, status;
    used += (size_t)snprintf(text, sizeof text, "t_s,qpd_V\n");
    for (i = 0; i < 100; ++i) used += (size_t)snprintf(text + used, sizeof text - used, "%g,%d\n", 0.002 * i, i);
    path = write_file("real", text);
    snprintf(uri, sizeof uri, "replay:%s", path);
    OTF_ASSERT_OK(otf_detector_open(&d, uri, NULL));
    OTF_ASSERT_OK(otf_detector_read(v, 1, &s, d));
    ck_assert_double_eq(v[0], 0);
    otf_test_sleep_s(0.05);
    OTF_ASSERT_OK(otf_detector_read(v, 1, &s, d));
    ck_assert_uint_ge(s.index, 25);
    ck_assert_double_eq(v[0], (double)s.index);
    ck_assert_uint_eq(s.skipped, s.index - 1);
    otf_test_sleep_s(0.25);
    status = otf_detector_read(v, 1, &s, d);
    ck_assert_int_eq(status, OTF_E_END_OF_STREAM);
    otf_detector_free(d);
    unlink(path);
}
END_TEST

START_TEST(replay_refuses_bad_traces) {
    static const struct {
        const char *text, *fragment;
    } cases[] = {
        {"", "has no header"},
        {"t_s,x_V\n", "has no rows"},
        {"time,x_V\n0,1\n", "the header must be t_s,NAME_V"},
        {"t_s,x\n0,1\n", "column 'x' must be a name ending in _V"},
        {"t_s,x_V,x_V\n0,1,2\n", "column 'x_V' occurs twice"},
        {"t_s,x_V,y_V\n0,1\n", "line 2: 2 fields; the header has 3"},
        {"t_s,x_V\n0,nan\n", "line 2 x_V"},
        {"t_s,x_V\n0,0x10\n", "line 2 x_V"},
        {"t_s,x_V\n0,1\n0,2\n", "line 3: t_s must increase"},
        {"t_s,x_V\n0,1\n\n0.1,2\n", "line 3: an empty line inside the data"},
        {"t_s,a_V,b_V,c_V,d_V,e_V,f_V,g_V,h_V,i_V\n", "9 channels; at most 8"},
    };
    size_t i;
    char uri[256];
    otf_detector *d = NULL;
    for (i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        const char *path = write_file("bad", cases[i].text);
        snprintf(uri, sizeof uri, "replay:%s", path);
        OTF_ASSERT_FAILS(otf_detector_open(&d, uri, NULL), OTF_E_INVALID_ARG, cases[i].fragment);
        unlink(path);
    }
    OTF_ASSERT_FAILS(otf_detector_open(&d, "replay:/nonexistent/trace.csv", NULL), OTF_E_INVALID_ARG,
                     "No such file or directory");
    OTF_ASSERT_FAILS(otf_detector_open(&d, "replay:/dev/zero", NULL), OTF_E_INVALID_ARG, "not a regular file");
    OTF_ASSERT_FAILS(otf_detector_open(&d, "replay:/tmp/x.csv?pace=fast", NULL), OTF_E_INVALID_ARG,
                     "pace must be real or rows");
    /* Trailing empty lines are allowed. */
    {
        const char *path = write_file("trailing", "t_s,x_V\r\n0,1\r\n\r\n\n");
        snprintf(uri, sizeof uri, "replay:%s", path);
        OTF_ASSERT_OK(otf_detector_open(&d, uri, NULL));
        otf_detector_free(d);
        unlink(path);
    }
}
END_TEST

START_TEST(offset_um_known_answers_and_refusals) {
    const double volts[3] = {1.0, -2.0, 0.5}, zero[3] = {0.5, 0.0, 0.5}, rd[3] = {0.2, -0.3, 7.254};
    const double bad_rd[2] = {0.2, 0.0}, nan_volts[2] = {NAN, 0};
    double out[3];
    OTF_ASSERT_OK(otf_detector_offset_um(out, 3, volts, zero, rd, 3));
    ck_assert_double_eq_tol(out[0], 0.1, 1e-15);
    ck_assert_double_eq_tol(out[1], 0.6, 1e-15);
    ck_assert_double_eq(out[2], 0);
    OTF_ASSERT_OK(otf_detector_offset_um(out, 3, volts, NULL, rd, 3));
    ck_assert_double_eq_tol(out[0], 0.2, 1e-15);
    out[1] = 42;
    OTF_ASSERT_FAILS(otf_detector_offset_um(out, 3, volts, NULL, bad_rd, 2), OTF_E_INVALID_ARG, "rd_um_per_V[1]");
    ck_assert_double_eq(out[1], 42); /* nothing written on failure */
    OTF_ASSERT_FAILS(otf_detector_offset_um(out, 3, nan_volts, NULL, rd, 2), OTF_E_INVALID_ARG, "volts[0]");
    OTF_ASSERT_FAILS(otf_detector_offset_um(out, 1, volts, NULL, rd, 2), OTF_E_CAPACITY, "out_offset_um");
    OTF_ASSERT_FAILS(otf_detector_offset_um(out, 3, volts, NULL, rd, 0), OTF_E_INVALID_ARG, "count");
    OTF_ASSERT_FAILS(otf_detector_offset_um(NULL, 3, volts, NULL, rd, 3), OTF_E_NULL, "out_offset_um");
    OTF_ASSERT_FAILS(otf_detector_offset_um(out, 3, NULL, NULL, rd, 3), OTF_E_NULL, "volts");
}
END_TEST

START_TEST(handle_calls_are_null_safe_and_checked) {
    otf_sim_world_options o;
    otf_sim_world *world = NULL;
    otf_detector *d = NULL;
    otf_detector_sample s = sample_info();
    otf_detector_options opts;
    double v[2], lo, hi;
    int32_t count;
    char name[2];
    otf_detector_free(NULL);
    ck_assert_int_eq(otf_detector_last_error_copy(name, sizeof name, NULL), OTF_E_NULL);
    ck_assert_int_eq(otf_detector_device_info_copy(name, sizeof name, NULL), OTF_E_NULL);
    OTF_ASSERT_FAILS(otf_detector_channel_count(&count, NULL), OTF_E_NULL, "detector");
    OTF_ASSERT_FAILS(otf_detector_read(v, 2, NULL, NULL), OTF_E_NULL, "detector");
    OTF_ASSERT_FAILS(otf_detector_open(NULL, "sim:", NULL), OTF_E_NULL, "out");
    OTF_ASSERT_FAILS(otf_detector_open(&d, NULL, NULL), OTF_E_NULL, "uri");
    OTF_ASSERT_OK(otf_detector_options_init(&opts, sizeof opts));
    opts.timeout_s = 61;
    OTF_ASSERT_FAILS(otf_detector_open(&d, "sim:", &opts), OTF_E_DOMAIN, "timeout_s");
    OTF_ASSERT_OK(otf_sim_world_options_init(&o, sizeof o));
    o.clock = OTF_SIM_CLOCK_MANUAL;
    OTF_ASSERT_OK(otf_sim_world_new(&world, "detector-api", NULL, &o));
    OTF_ASSERT_OK(otf_detector_open(&d, "sim:?world=detector-api", NULL));
    OTF_ASSERT_FAILS(otf_detector_read(v, 1, NULL, d), OTF_E_CAPACITY, "out_volts holds 1");
    OTF_ASSERT_FAILS(otf_detector_read(NULL, 2, NULL, d), OTF_E_NULL, "out_volts");
    s.struct_size = 6;
    OTF_ASSERT_FAILS(otf_detector_read(v, 2, &s, d), OTF_E_STRUCT_SIZE, "otf_detector_sample");
    OTF_ASSERT_FAILS(otf_detector_channel_range(&lo, &hi, d, 2), OTF_E_INVALID_ARG, "channel 2 does not exist");
    OTF_ASSERT_FAILS(otf_detector_channel_name_copy(name, sizeof name, d, -1), OTF_E_INVALID_ARG, "channel -1");
    /* A short buffer gets a truncated name and the full length. */
    ck_assert_int_eq(otf_detector_channel_name_copy(name, 1, d, 0), 1);
    ck_assert_str_eq(name, "");
    /* An older, shorter sample struct is filled as far as it goes. */
    s.struct_size = (uint32_t)(sizeof(uint32_t) + sizeof(int32_t) + sizeof(double));
    s.index = 12345;
    OTF_ASSERT_OK(otf_detector_read(v, 2, &s, d));
    ck_assert_int_eq(s.channel_count, 2);
    ck_assert_uint_eq(s.index, 12345);
    otf_detector_free(d);
    otf_sim_world_free(world);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("detector");
    TCase *tc = tcase_create("detector");
    tcase_set_timeout(tc, 30);
    tcase_add_test(tc, comedi_reads_volts_with_comedis_conversion);
    tcase_add_test(tc, comedi_calls_follow_the_protocol_page);
    tcase_add_test(tc, comedi_flags_the_ends_of_the_range);
    tcase_add_test(tc, comedi_refuses_bad_channel_lists_and_subdevices);
    tcase_add_test(tc, comedi_failing_mid_run_faults_the_handle);
    tcase_add_test(tc, comedi_stuck_driver_is_a_stall);
    tcase_add_test(tc, sim_volts_are_the_true_offset_over_rd);
    tcase_add_test(tc, sim_noise_and_saturation);
    tcase_add_test(tc, sim_refuses_bad_keys);
    tcase_add_test(tc, replay_plays_a_trace_row_by_row);
    tcase_add_test(tc, replay_in_real_time_skips_what_the_caller_misses);
    tcase_add_test(tc, replay_refuses_bad_traces);
    tcase_add_test(tc, offset_um_known_answers_and_refusals);
    tcase_add_test(tc, handle_calls_are_null_safe_and_checked);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
