/* roi+CAMERA, a camera's region of interest as the bead's position detector
 * (otforce/detector.h), on the simulated rig with a 64 x 64 px region at 1000 frames/s:
 * the offsets against the world's true ones, the session's trap force from them against
 * the world's true force (error and delay), a bead pressed into an anchor felt within
 * 2 ms, frames without the bead counted and never made up, and every refusal (a region
 * outside the sensor or without the beam, no bead, a camera below the rate, no geometry).
 * Manual-clock worlds: the same run on every machine, faster than real time. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define OTF_TEST_LAST_ERROR otf_drivers_last_error
#include "otf_test.h"
#include "otforce/drivers.h"
#include "otforce/otforce.h"

#define STEP 0.0005   /* the world's Langevin step */

/* A sanitizer build, whose rendering and detection are 100 times slower, runs half the
 * ticks and a third of the runs of the long tests. */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SHORTER 2
#else
#define SHORTER 1
#endif
#define MAX_STEPS 2400
#define R_BEAD 1.75
#define R_ANCHOR 1.845

/* The default world: the beam at camera (50, 50) um = pixel (250, 250); 64 x 64 px around it. */
#define ROI "fps=1000&roi=218,218,64,64"

static otf_detector_sample sample_info(void) {
    otf_detector_sample s;
    memset(&s, 0, sizeof s);
    s.struct_size = sizeof s;
    return s;
}

static otf_sim_world *manual_world(const char *name, int32_t specimen, otf_sim_world_options *o) {
    otf_sim_world *world = NULL;
    OTF_ASSERT_OK(otf_sim_world_options_init(o, sizeof *o));
    o->clock = OTF_SIM_CLOCK_MANUAL;
    o->specimen = specimen;
    OTF_ASSERT_OK(otf_sim_world_new(&world, name, NULL, o));
    return world;
}

static otf_detector *open_detector(const char *uri) {
    otf_detector *d = NULL;
    OTF_ASSERT_OK(otf_detector_open(&d, uri, NULL));
    return d;
}

/* The session of the world's trap (otforce/trap.h's defaults; the bead at the beam's
 * height), feeding back the measured trap force. */
static otf_session *trap_session(const otf_sim_world_options *o, const double stage[3]) {
    otf_session_options so;
    otf_session *s = NULL;
    OTF_ASSERT_OK(otf_session_options_init(&so, sizeof so));
    memcpy(so.beam_camera_um, o->beam_camera_um, sizeof so.beam_camera_um);
    so.feedback_mode = OTF_FEEDBACK_TRAP;
    so.trap_height_um = o->beam_camera_um[2] - stage[2];
    OTF_ASSERT_OK(otf_session_new(&s, stage, &so));
    return s;
}

static void tick(otf_session_output *out, otf_session *s, double t, const double *offset, double offset_t) {
    otf_session_input in;
    memset(&in, 0, sizeof in);
    in.struct_size = sizeof in;
    in.time_s = t;
    if (offset != NULL) {
        in.bead_offset_um[0] = offset[0];
        in.bead_offset_um[1] = offset[1];
        in.bead_offset_time_s = offset_t;
        in.bead_offset_measured = 1;
    }
    memset(out, 0, sizeof *out);
    out->struct_size = sizeof *out;
    OTF_ASSERT_OK(otf_session_tick(out, s, &in));
}

/* The stage drives the fluid past the trapped bead in a 4 Hz sine of 1 um (25 um/s at
 * most, below the escape speed) for 1.2 s (0.6 s in a sanitizer build). Every 0.5 ms step the world's true offset (its sim:
 * detector without noise, Rd 1) and the optical force there (the trap model) are kept;
 * every 1 ms the region of interest is read and the session ticks with its new frame.
 * - Each frame's offset matches the true offset over its 1 ms exposure within 10 nm rms.
 * - The session's force matches the world's true force (the trap model's at the true
 *   offset, averaged over 20 ms, centred: most of the Brownian force removed, the 4 Hz
 *   drive kept to 1 %) best at a lag near the delay its summary states, closer than the
 *   raw kappa x of the frames, which carries the whole Brownian force. */
START_TEST(roi_offsets_and_force_follow_the_truth) {
    enum { TICKS = 1200 / SHORTER, WARMUP = 200, MAX_LAG = 40, HALF_WINDOW = 20 };
    static double t_true[MAX_STEPS], x_true[MAX_STEPS][2], f_true[MAX_STEPS];
    static double f_mean[TICKS], f_est[TICKS], f_raw[TICKS];
    otf_sim_world_options o;
    otf_sim_world *world = manual_world("roi-truth", OTF_SIM_SPECIMEN_DEFAULT, &o);
    otf_stage *stage = NULL;
    otf_detector *truth = NULL, *roi = NULL;
    otf_trap *trap = NULL;
    otf_session *session = NULL;
    otf_session_summary sum;
    double start[3], v[3], err2[2] = {0, 0}, bias[2] = {0, 0}, best = HUGE_VAL, rms0 = 0, raw_rms = 0;
    double mean = 0, sd = 0, t0 = 0;
    int32_t id = 0, unit = -1;
    int steps = 0, frames = 0, k, j, best_lag = 0, n;
    uint64_t last_index = UINT64_MAX;
    otf_detector_sample s = sample_info();
    OTF_ASSERT_OK(otf_stage_open(&stage, "sim:?world=roi-truth", NULL));
    OTF_ASSERT_OK(otf_sim_world_stage(start, 1, world));
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    ck_assert_int_eq(id, 2);
    truth = open_detector("sim:?world=roi-truth&noise_V=0&rd_um_per_V=1");
    roi = open_detector("roi+sim:?world=roi-truth&" ROI);
    OTF_ASSERT_OK(otf_detector_unit(&unit, roi));
    ck_assert_int_eq(unit, OTF_DETECTOR_UNIT_UM);
    OTF_ASSERT_OK(otf_trap_new(&trap, NULL));
    session = trap_session(&o, start);
    OTF_ASSERT_OK(otf_sim_world_time(&t0, world));
    for (k = 0; k < TICKS; ++k) {
        double t = 0;
        for (j = 0; j < 2; ++j) {
            double target[3];
            OTF_ASSERT_OK(otf_sim_world_time(&t, world));
            memcpy(target, start, sizeof target);
            target[0] += 1.0 * sin(2 * 3.14159265358979323846 * 4.0 * (t - t0 + STEP));
            OTF_ASSERT_OK(otf_stage_move(NULL, 0, NULL, stage, target));
            OTF_ASSERT_OK(otf_sim_world_advance(world, STEP));
            OTF_ASSERT_OK(otf_detector_read(v, 2, &s, truth));
            t_true[steps] = s.time_s;
            x_true[steps][0] = v[0];
            x_true[steps][1] = v[1];
            {
                const double d[3] = {v[0], v[1], 0};
                double f[3];
                OTF_ASSERT_OK(otf_trap_restoring_force(f, 1, trap, d, 1));
                f_true[steps] = f[0];
            }
            ++steps;
        }
        t = t_true[steps - 1];
        s = sample_info();
        OTF_ASSERT_OK(otf_detector_read(v, 2, &s, roi));
        ck_assert_uint_eq(s.undetected, 0);
        if (s.index != last_index) {
            /* The truth over the frame's exposure: the steps within 0.5 ms of its middle. */
            double m[2] = {0, 0};
            int i, c = 0;
            for (i = 0; i < steps; ++i)
                if (fabs(t_true[i] - s.time_s) <= 0.5e-3 + 1e-9) m[0] += x_true[i][0], m[1] += x_true[i][1], ++c;
            ck_assert_int_gt(c, 0);
            for (i = 0; i < 2; ++i) {
                const double e = v[i] - m[i] / c;
                err2[i] += e * e;
                bias[i] += e;
            }
            ++frames;
            last_index = s.index;
            {
                otf_session_output out;
                const double d[3] = {v[0], v[1], 0};
                double f[3];
                tick(&out, session, t, v, s.time_s);
                f_est[k] = out.trap_force_pN[0];
                OTF_ASSERT_OK(otf_trap_restoring_force(f, 1, trap, d, 1));
                f_raw[k] = f[0];
            }
        } else {
            otf_session_output out;
            tick(&out, session, t, NULL, 0);
            f_est[k] = out.trap_force_pN[0];
            f_raw[k] = f_raw[k > 0 ? k - 1 : 0];
        }
    }
    /* The true mean force at each tick (its second step), 20 ms centred. */
    for (k = HALF_WINDOW; k < TICKS - HALF_WINDOW; ++k) {
        double acc = 0;
        for (j = 2 * (k - HALF_WINDOW) + 1; j <= 2 * (k + HALF_WINDOW) + 1; ++j) acc += f_true[j];
        f_mean[k] = acc / (4 * HALF_WINDOW + 1);
    }
    n = TICKS - HALF_WINDOW - MAX_LAG - WARMUP;
    for (k = WARMUP; k < TICKS - HALF_WINDOW - MAX_LAG; ++k) mean += f_mean[k] / n;
    for (k = WARMUP; k < TICKS - HALF_WINDOW - MAX_LAG; ++k) sd += pow(f_mean[k] - mean, 2) / n;
    sd = sqrt(sd);
    for (j = 0; j <= MAX_LAG; ++j) {
        double e2 = 0;
        for (k = WARMUP; k < TICKS - HALF_WINDOW - MAX_LAG; ++k) e2 += pow(f_est[k + j] - f_mean[k], 2);
        e2 = sqrt(e2 / n);
        if (j == 0) rms0 = e2;
        if (e2 < best) best = e2, best_lag = j;
    }
    for (k = WARMUP; k < TICKS - HALF_WINDOW - MAX_LAG; ++k) raw_rms += pow(f_raw[k] - f_mean[k], 2);
    raw_rms = sqrt(raw_rms / n);
    memset(&sum, 0, sizeof sum);
    sum.struct_size = sizeof sum;
    OTF_ASSERT_OK(otf_session_get_summary(&sum, session));
    fprintf(stderr,
            "roi: %d frames of %d ticks, %llu dropped; offset error rms x %.1f nm y %.1f nm, bias x %.1f "
            "nm y %.1f nm; true mean force sd %.3f pN; session force error rms %.3f pN at lag 0, %.3f pN "
            "at its best lag %d ms (raw kappa x %.3f pN); summary delay %.1f ms\n",
            frames, TICKS, (unsigned long long)s.dropped, 1e3 * sqrt(err2[0] / frames),
            1e3 * sqrt(err2[1] / frames), 1e3 * bias[0] / frames, 1e3 * bias[1] / frames, sd, rms0, best,
            best_lag, raw_rms, 1e3 * sum.filter_delay_s);
    ck_assert_int_ge(frames, TICKS - 5);
    ck_assert_double_lt(sqrt(err2[0] / frames), 0.010);
    ck_assert_double_lt(sqrt(err2[1] / frames), 0.010);
    ck_assert_double_lt(fabs(bias[0] / frames), 0.004);
    ck_assert_double_lt(fabs(bias[1] / frames), 0.004);
    ck_assert_double_gt(sd, 0.5);  /* the drive is there to follow */
    ck_assert_double_lt(best, 0.15 * sd);
    /* The truth keeps some Brownian force (its 20 ms average of a 3.3 ms relaxation). */
    ck_assert_double_lt(best, 0.9 * raw_rms);
    ck_assert_double_le(fabs(best_lag * 1e-3 - sum.filter_delay_s), 0.005 + 0.5 * sum.filter_delay_s);
    ck_assert_uint_eq(sum.bead_offsets_refused, 0);
    otf_session_free(session);
    otf_trap_free(trap);
    otf_detector_free(roi);
    otf_detector_free(truth);
    otf_stage_free(stage);
    otf_sim_world_free(world);
}
END_TEST

/* A bead held 4 um from an anchor on an empty coverslip, and the stage that carries the
 * anchor into it at 30 um/s (0.7 v_max: 40 um/s drags this bead, 1.925 um above the glass,
 * with 3.1 pN, at the escape force); one session tick per 1 ms of the world. */
#define PUSH_UM_S 30.0
#define PUSH_RUNS (20 / (2 * SHORTER - 1))
typedef struct push {
    otf_sim_world *world;
    otf_stage *stage;
    otf_detector *roi;
    otf_session *session;
    double start[3], anchor[3];
    uint64_t last_index;
    otf_detector_sample s;
    double error_um;  /* the last frame's offset less the true offset now, along x */
    int held;         /* the bead is still in the trap */
} push;

static void push_open(push *p, int run) {
    char name[32], uri[128];
    otf_sim_world_options o;
    double bead[3];
    int32_t id = 0;
    int k;
    memset(p, 0, sizeof *p);
    snprintf(name, sizeof name, "roi-contact-%d", run);
    OTF_ASSERT_OK(otf_sim_world_options_init(&o, sizeof o));
    o.clock = OTF_SIM_CLOCK_MANUAL;
    o.specimen = OTF_SIM_SPECIMEN_EMPTY;
    o.seed = 100 + (uint64_t)run;
    OTF_ASSERT_OK(otf_sim_world_new(&p->world, name, NULL, &o));
    OTF_ASSERT_OK(otf_sim_world_stage(p->start, 1, p->world));
    for (k = 0; k < 3; ++k) bead[k] = o.beam_camera_um[k] - p->start[k];
    memcpy(p->anchor, bead, sizeof p->anchor);
    p->anchor[0] += R_BEAD + R_ANCHOR + 4.0;
    p->anchor[2] = R_ANCHOR;
    OTF_ASSERT_OK(otf_sim_world_add_sphere(p->world, 1, OTF_SPHERE_MOBILE, bead, R_BEAD));
    OTF_ASSERT_OK(otf_sim_world_add_sphere(p->world, 2, OTF_SPHERE_ANCHOR, p->anchor, R_ANCHOR));
    snprintf(uri, sizeof uri, "sim:?world=%s", name);
    OTF_ASSERT_OK(otf_stage_open(&p->stage, uri, NULL));
    OTF_ASSERT_OK(otf_sim_world_trap(&id, p->world));
    ck_assert_int_eq(id, 1);
    snprintf(uri, sizeof uri, "roi+sim:?world=%s&" ROI, name);
    p->roi = open_detector(uri);
    p->session = trap_session(&o, p->start);
    p->last_index = UINT64_MAX;
}

/* Tick k: the stage on for 1 ms, the newest frame into the session. Returns the session's
 * trap force along x; *contact says whether the bead touches the anchor. */
static double push_tick(push *p, int k, int *contact) {
    otf_session_output out;
    double target[3], v[2], bead[3], d2 = 0, t = 0;
    int32_t id = 0;
    int j;
    for (j = 0; j < 2; ++j) {
        memcpy(target, p->start, sizeof target);
        target[0] -= PUSH_UM_S * (k + 0.5 * (j + 1)) * 1e-3;
        OTF_ASSERT_OK(otf_stage_move(NULL, 0, NULL, p->stage, target));
        OTF_ASSERT_OK(otf_sim_world_advance(p->world, STEP));
    }
    OTF_ASSERT_OK(otf_sim_world_time(&t, p->world));
    p->s = sample_info();
    OTF_ASSERT_OK(otf_detector_read(v, 2, &p->s, p->roi));
    tick(&out, p->session, t, p->s.index != p->last_index ? v : NULL, p->s.time_s);
    p->last_index = p->s.index;
    OTF_ASSERT_OK(otf_sim_world_bead(bead, 1, &id, p->world));
    OTF_ASSERT_OK(otf_sim_world_stage(target, 1, p->world));
    p->held = id != 0;
    *contact = 0;
    if (!p->held) return out.trap_force_pN[0];
    /* The anchor is fixed to the glass: sample coordinates, as the bead's. */
    for (j = 0; j < 3; ++j) d2 += (bead[j] - p->anchor[j]) * (bead[j] - p->anchor[j]);
    *contact = sqrt(d2) <= R_BEAD + R_ANCHOR + 1e-3;
    p->error_um = v[0] - (bead[0] - (50.0 - target[0]));  /* the beam at camera x 50 um */
    return out.trap_force_pN[0];
}

static void push_free(push *p) {
    otf_session_free(p->session);
    otf_detector_free(p->roi);
    otf_stage_free(p->stage);
    otf_sim_world_free(p->world);
}

/* The drag already pulls the bead back (-x), and the contact pushes it further: the
 * session's trap force on the bead (+x, back towards the beam) grows. 2 ms after the first
 * true contact it has grown by more than the spread of its 2 ms changes before, in 19 of
 * 20 runs (the shape of test_feedback's a_contact_is_felt_within_two_ms, through the
 * camera, whose frames are 1 ms exposures stamped at their middle, with the anchor inside
 * the region at the contact), and the frames' offsets stay within 50 nm of the truth while
 * the bead touches the anchor. How many beads the push has taken out of the trap 4 ms
 * after the contact is printed. (6 runs, 5 felt, in a sanitizer build.) */
START_TEST(a_contact_through_the_roi_is_felt_within_two_ms) {
    int run, felt = 0, clear = 0, escaped = 0;
    double worst_error_um = 0;
    for (run = 0; run < PUSH_RUNS; ++run) {
        push p;
        double before[400], at_contact = 0, jitter = 0;
        int k, contact = 0, contact_tick = -1;
        push_open(&p, run);
        for (k = 0; k < 400 && contact_tick < 0; ++k) {
            before[k] = push_tick(&p, k, &contact);
            if (contact) contact_tick = k, at_contact = before[k];
        }
        ck_assert_msg(contact_tick > 80, "run %d: contact at tick %d", run, contact_tick);
        /* The jitter once the drag's onset has passed the filter. */
        for (k = 40; k + 2 < 80; ++k) jitter += pow(before[k + 2] - before[k], 2);
        jitter = sqrt(jitter / 38);
        for (k = 1; k <= 4; ++k) {
            const double change = push_tick(&p, contact_tick + k, &contact) - at_contact;
            if (p.held && fabs(p.error_um) > worst_error_um) worst_error_um = fabs(p.error_um);
            if (k == 4 && !p.held) ++escaped;
            if (k == 2 && change > jitter) ++felt;
            if (k == 4 && change > 5 * jitter) ++clear;
        }
        ck_assert_uint_eq(p.s.undetected, 0);
        push_free(&p);
    }
    fprintf(stderr, "roi contact: the trap force grew beyond the jitter 2 ms after contact in %d of %d runs; "
                    "after 4 ms beyond 5 x the jitter in %d, the bead pushed out of the trap by then in %d; the "
                    "frames' largest x error while in contact and held %.1f nm\n",
            felt, PUSH_RUNS, clear, escaped, 1e3 * worst_error_um);
    ck_assert_int_ge(felt, PUSH_RUNS - 1);
    ck_assert_double_lt(worst_error_um, 0.050);
}
END_TEST

/* A bead taken out of the region: its frames give no offset. Reads go on returning the
 * last frame that showed it, with that frame's time and index, count the rest as
 * undetected, and never fault; the bead back at the beam is found again. */
START_TEST(frames_without_the_bead_are_counted_not_made_up) {
    otf_sim_world_options o;
    otf_sim_world *world = manual_world("roi-gone", OTF_SIM_SPECIMEN_DEFAULT, &o);
    otf_detector *roi;
    otf_detector_sample s = sample_info(), before = sample_info();
    double v[2], kept[2], bead[3], stage[3], away[3];
    int32_t id = 0, fault = -1;
    int k;
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    roi = open_detector("roi+sim:?world=roi-gone&" ROI);
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.002));
    OTF_ASSERT_OK(otf_detector_read(v, 2, &before, roi));
    before = sample_info();
    OTF_ASSERT_OK(otf_detector_read(kept, 2, &before, roi));
    ck_assert_uint_eq(before.undetected, 0);
    OTF_ASSERT_OK(otf_sim_world_bead(bead, 1, &id, world));
    OTF_ASSERT_OK(otf_sim_world_stage(stage, 1, world));
    memcpy(away, bead, sizeof away);
    away[0] += 4.0;  /* inside the region, 4 um from the beam: not held */
    OTF_ASSERT_OK(otf_sim_world_place_sphere(world, id, away));
    for (k = 0; k < 20; ++k) {
        OTF_ASSERT_OK(otf_sim_world_advance(world, 0.001));
        s = sample_info();
        OTF_ASSERT_OK(otf_detector_read(v, 2, &s, roi));
        ck_assert_uint_eq(s.index, before.index);
        ck_assert_double_eq(s.time_s, before.time_s);
        ck_assert_double_eq(v[0], kept[0]);
        ck_assert_double_eq(v[1], kept[1]);
    }
    ck_assert_uint_ge(s.undetected, 19);
    ck_assert_uint_le(s.undetected, 21);
    OTF_ASSERT_OK(otf_detector_fault(&fault, roi));
    ck_assert_int_eq(fault, OTF_OK);
    /* Back under the beam. */
    for (k = 0; k < 3; ++k) away[k] = o.beam_camera_um[k] - stage[k];
    OTF_ASSERT_OK(otf_sim_world_place_sphere(world, id, away));
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.003));
    s = sample_info();
    OTF_ASSERT_OK(otf_detector_read(v, 2, &s, roi));
    ck_assert_uint_gt(s.index, before.index);
    ck_assert_double_lt(hypot(v[0], v[1]), 0.2);
    otf_detector_free(roi);
    otf_sim_world_free(world);
}
END_TEST

/* What the handle says about itself: um, channels x and y with the region's extent, the
 * geometry it used; a sim: camera's own geometry is overridden by the options'. */
START_TEST(roi_describes_itself_and_takes_the_callers_geometry) {
    otf_sim_world_options o;
    otf_sim_world *world = manual_world("roi-info", OTF_SIM_SPECIMEN_DEFAULT, &o);
    otf_detector *roi = NULL, *shifted = NULL;
    otf_detector_options opts;
    otf_detector_sample s = sample_info();
    double lo, hi, v[2], w[2];
    int32_t id = 0, count = 0;
    char text[512];
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    roi = open_detector("roi+sim:?world=roi-info&" ROI);
    OTF_ASSERT_OK(otf_detector_channel_count(&count, roi));
    ck_assert_int_eq(count, 2);
    ck_assert_int_eq(otf_detector_channel_name_copy(text, sizeof text, roi, 1), 1);
    ck_assert_str_eq(text, "y");
    /* Pixels 218-281 around the beam's 250, half a pixel beyond the centres. */
    OTF_ASSERT_OK(otf_detector_channel_range(&lo, &hi, roi, 0));
    ck_assert_double_eq_tol(lo, (218 - 0.5) * 0.2 - 50, 1e-9);
    ck_assert_double_eq_tol(hi, (282 - 0.5) * 0.2 - 50, 1e-9);
    ck_assert_int_gt(otf_detector_device_info_copy(text, sizeof text, roi), 0);
    ck_assert_ptr_nonnull(strstr(text, "frame_px=64x64"));
    ck_assert_ptr_nonnull(strstr(text, "beam_camera_um=50,50"));
    ck_assert_ptr_nonnull(strstr(text, "live=0"));
    OTF_ASSERT_OK(otf_detector_options_init(&opts, sizeof opts));
    ck_assert(isnan(opts.beam_camera_um[0]) && isnan(opts.pixel_size_um));
    /* The caller's beam 0.4 um further right: every offset 0.4 um less. */
    memcpy(opts.beam_camera_um, o.beam_camera_um, sizeof opts.beam_camera_um);
    opts.beam_camera_um[0] += 0.4;
    opts.pixel_size_um = o.pixel_size_um;
    OTF_ASSERT_OK(otf_detector_open(&shifted, "roi+sim:?world=roi-info&" ROI "&seed=1", &opts));
    OTF_ASSERT_OK(otf_sim_world_advance(world, 0.002));
    OTF_ASSERT_OK(otf_detector_read(v, 2, &s, roi));
    OTF_ASSERT_OK(otf_detector_read(w, 2, &s, shifted));
    ck_assert_double_eq_tol(w[0], v[0] - 0.4, 0.02);
    ck_assert_double_eq_tol(w[1], v[1], 0.02);
    ck_assert_double_gt(s.detect_s, 0);
    ck_assert_double_eq(s.latency_s, 0);  /* a manual world has no latency to state */
    otf_detector_free(shifted);
    otf_detector_free(roi);
    otf_sim_world_free(world);
}
END_TEST

/* Bad inputs, each refused at open with a message that says what is wrong. */
START_TEST(roi_refuses_what_it_cannot_measure) {
    otf_sim_world_options o;
    otf_sim_world *world = manual_world("roi-bad", OTF_SIM_SPECIMEN_DEFAULT, &o);
    otf_sim_world *empty = manual_world("roi-empty", OTF_SIM_SPECIMEN_EMPTY, &o);
    otf_sim_world *big = NULL;
    otf_detector *d = NULL;
    otf_detector_options opts;
    int32_t id = 0;
    char uri[512];
    OTF_ASSERT_OK(otf_sim_world_trap(&id, world));
    /* A region outside the sensor (the camera refuses it), or without the beam. */
    OTF_ASSERT_FAILS(otf_detector_open(&d, "roi+sim:?world=roi-bad&fps=1000&roi=350,350,64,64", NULL),
                     OTF_E_INVALID_ARG, "within the 384 x 384 px sensor");
    OTF_ASSERT_FAILS(otf_detector_open(&d, "roi+sim:?world=roi-bad&fps=1000&roi=0,0,64,64", NULL),
                     OTF_E_INVALID_ARG, "the region of interest must hold the beam");
    /* No bead at the beam. */
    OTF_ASSERT_FAILS(otf_detector_open(&d, "roi+sim:?world=roi-empty&" ROI, NULL), OTF_E_INVALID_ARG,
                     "no bead at the beam");
    /* A camera slower than the rate asked for; the same one with a lower rate is fine. */
    OTF_ASSERT_FAILS(otf_detector_open(&d, "roi+sim:?world=roi-bad&fps=100&roi=218,218,64,64", NULL),
                     OTF_E_INVALID_ARG, "below min_rate_hz 500");
    OTF_ASSERT_OK(otf_detector_open(&d, "roi+sim:?world=roi-bad&fps=100&roi=218,218,64,64&min_rate_hz=50", NULL));
    otf_detector_free(d);
    d = NULL;
    OTF_ASSERT_FAILS(otf_detector_open(&d, "roi+sim:?world=roi-bad&" ROI "&min_rate_hz=0", NULL),
                     OTF_E_INVALID_ARG, "min_rate_hz must lie in [1, 20000]");
    /* The camera's own keys are still checked. */
    OTF_ASSERT_FAILS(otf_detector_open(&d, "roi+sim:?world=roi-bad&" ROI "&rate=3", NULL), OTF_E_INVALID_ARG,
                     "rate");
    /* A real-time 1024 x 1024 px frame at 1000 frames/s: its rendering drops most frames,
     * and the open says how many it got. (A sanitizer's slowdown is not the camera's.) */
    if (SHORTER == 1) {
        OTF_ASSERT_OK(otf_sim_world_options_init(&o, sizeof o));
        o.sensor_width_px = o.sensor_height_px = 1024;
        OTF_ASSERT_OK(otf_sim_world_new(&big, "roi-big", NULL, &o));
        OTF_ASSERT_OK(otf_sim_world_trap(&id, big));
        OTF_ASSERT_FAILS(otf_detector_open(&d, "roi+sim:?world=roi-big&fps=1000", NULL), OTF_E_INVALID_ARG,
                         "dropped");
    }
    /* A camera that is not a sim: one needs the geometry from the caller. */
    snprintf(uri, sizeof uri, "roi+file://%s/real/beads_ch3.png", OTF_TEST_DATA_DIR);
    OTF_ASSERT_FAILS(otf_detector_open(&d, uri, NULL), OTF_E_INVALID_ARG, "needs the rig's geometry");
    OTF_ASSERT_OK(otf_detector_options_init(&opts, sizeof opts));
    opts.beam_camera_um[0] = opts.beam_camera_um[1] = 10;
    opts.pixel_size_um = -1;
    OTF_ASSERT_FAILS(otf_detector_open(&d, uri, &opts), OTF_E_INVALID_ARG, "pixel_size_um");
    ck_assert_ptr_null(d);
    otf_sim_world_free(big);
    otf_sim_world_free(empty);
    otf_sim_world_free(world);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("roi_detector");
    TCase *tc = tcase_create("roi_detector");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, roi_offsets_and_force_follow_the_truth);
    tcase_add_test(tc, a_contact_through_the_roi_is_felt_within_two_ms);
    tcase_add_test(tc, frames_without_the_bead_are_counted_not_made_up);
    tcase_add_test(tc, roi_describes_itself_and_takes_the_callers_geometry);
    tcase_add_test(tc, roi_refuses_what_it_cannot_measure);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
