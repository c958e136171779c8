/* Measured trap-force feedback in the session (otforce/session.h, "Measured trap force";
 * physics.md section 11): the filtered force against the truth of a simulated Langevin
 * bead, the passivity of the closed loop hand - session - stage - bead across gains and
 * detector delays, no limit cycle, the force of a contact within 2 ms, and bad inputs.
 * The bead is stepped by otforce/trap.h (Euler-Maruyama) with a hard obstacle. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "otf_scenes.h"
#include "synthetic.h"

#define PERIOD 0.001
#define SUBSTEPS 5             /* Langevin steps per tick: 0.2 ms, inside the trap's limit */
#define DETECTOR_SD 0.005      /* um: the default detector_noise_um */
#define MAX_DELAY_TICKS 16
#define R_BEAD 1.75
#define R_OBSTACLE 1.845

/* A sanitizer build, 30 times slower, runs every other delay of the passivity grid. */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define DELAY_STEP 2
#else
#define DELAY_STEP 1
#endif

static const double beam[3] = {16.0, 16.0, 41.925};
static const double start_stage[3] = {40, 40, 40};

static otf_session_options feedback_options(int32_t mode, double gain) {
    otf_session_options o;
    OTF_ASSERT_OK(otf_session_options_init(&o, sizeof o));
    memcpy(o.beam_camera_um, beam, sizeof o.beam_camera_um);
    o.feedback_mode = mode;
    o.feedback_gain_N_per_pN = gain;
    return o;
}

static otf_trap *default_trap(uint64_t seed) {
    otf_trap *trap = NULL;
    OTF_ASSERT_OK(otf_trap_new(&trap, NULL));
    OTF_ASSERT_OK(otf_trap_seed(trap, seed));
    return trap;
}

static otf_session_input input_at(double t) {
    otf_session_input in;
    memset(&in, 0, sizeof in);
    in.struct_size = sizeof in;
    in.time_s = t;
    return in;
}

static void tick(otf_session_output *out, otf_session *s, const otf_session_input *in) {
    memset(out, 0, sizeof *out);
    out->struct_size = sizeof *out;
    OTF_ASSERT_OK(otf_session_tick(out, s, in));
}

/* A Langevin trace with a known mean: the stage drags the fluid at v(t) (a 1 Hz sine of
 * 30 um/s and a step to 20 um/s at 3 s), and the truth is the optical force at the mean
 * offset, which obeys gamma m' = F(m) + gamma v without the thermal kicks (physics.md
 * section 6). The detector adds its noise. The filtered force must be much closer to the
 * truth than the raw kappa x, at a lag near the one the summary states. */
START_TEST(filtered_force_follows_the_true_mean_force) {
    enum { TICKS = 5000, WARMUP = 500, MAX_LAG = 60 };
    static double truth[TICKS], estimate[TICKS], raw[TICKS];
    otf_session_options o = feedback_options(OTF_FEEDBACK_TRAP, 0.4);
    otf_session *s = NULL;
    otf_trap *trap = default_trap(11);
    otf_test_rng rng = {42};
    otf_session_summary sum;
    double x[3] = {0, 0, 0}, mean[3] = {0, 0, 0}, gamma = 0, f[3];
    double best_rms = HUGE_VAL, rms0 = 0, rms_raw = 0;
    int k, j, best_lag = 0;
    OTF_ASSERT_OK(otf_session_new(&s, start_stage, &o));
    {
        const double unit[3] = {1, 0, 0};
        OTF_ASSERT_OK(otf_trap_drag(f, 1, trap, unit, 1));
        gamma = f[0];
    }
    for (k = 0; k < TICKS; ++k) {
        const double t = 100.0 + k * PERIOD;
        const double v = k < 3000 ? 30.0 * sin(2 * 3.14159265358979323846 * k * PERIOD) : 20.0;
        const double vel[3] = {v, 0, 0};
        otf_session_input in = input_at(t);
        otf_session_output out;
        for (j = 0; j < SUBSTEPS; ++j) {
            double force[3];
            OTF_ASSERT_OK(otf_trap_step(x, 3, trap, x, vel, PERIOD / SUBSTEPS));
            OTF_ASSERT_OK(otf_trap_restoring_force(force, 1, trap, mean, 1));
            mean[0] += (force[0] / gamma + v) * PERIOD / SUBSTEPS;
            mean[1] += force[1] / gamma * PERIOD / SUBSTEPS;
            mean[2] += force[2] / gamma * PERIOD / SUBSTEPS;
        }
        for (j = 0; j < 3; ++j) in.bead_offset_um[j] = x[j] + DETECTOR_SD * otf_test_normal(&rng);
        in.bead_offset_time_s = t;
        in.bead_offset_measured = 1;
        tick(&out, s, &in);
        OTF_ASSERT_OK(otf_trap_restoring_force(f, 1, trap, mean, 1));
        truth[k] = f[0];
        estimate[k] = out.trap_force_pN[0];
        OTF_ASSERT_OK(otf_trap_restoring_force(f, 1, trap, in.bead_offset_um, 1));
        raw[k] = f[0];
        OTF_REQUIRE(isfinite(estimate[k]), "tick %d: the estimate is not finite", k);
    }
    for (j = 0; j <= MAX_LAG; ++j) {
        double e2 = 0;
        for (k = WARMUP; k < TICKS - MAX_LAG; ++k) e2 += pow(estimate[k + j] - truth[k], 2);
        e2 = sqrt(e2 / (TICKS - MAX_LAG - WARMUP));
        if (j == 0) rms0 = e2;
        if (e2 < best_rms) best_rms = e2, best_lag = j;
    }
    for (k = WARMUP; k < TICKS - MAX_LAG; ++k) rms_raw += pow(raw[k] - truth[k], 2);
    rms_raw = sqrt(rms_raw / (TICKS - MAX_LAG - WARMUP));
    memset(&sum, 0, sizeof sum);
    sum.struct_size = sizeof sum;
    OTF_ASSERT_OK(otf_session_get_summary(&sum, s));
    fprintf(stderr,
            "filter: raw kappa x %.3f pN rms, filtered %.3f pN rms at lag 0, %.3f pN at its "
            "best lag %d ms; summary: delay %.1f ms, noise %.3f pN, Brownian %.3f pN\n",
            rms_raw, rms0, best_rms, best_lag, sum.filter_delay_s * 1e3, sum.filter_noise_pN,
            sum.brownian_force_pN);
    ck_assert_uint_eq(sum.bead_offsets, TICKS);
    ck_assert_uint_eq(sum.bead_offsets_refused, 0);
    /* The raw force carries the whole Brownian force, sqrt(k_B T kappa) = 0.2 pN. */
    ck_assert_double_le(fabs(rms_raw - sum.brownian_force_pN), 0.3 * sum.brownian_force_pN);
    ck_assert_double_lt(rms0, 0.6 * rms_raw);
    ck_assert_double_lt(best_rms, 0.5 * rms_raw);
    /* The stated delay is the lag at which the estimate matches best, within a few ms. */
    ck_assert_double_le(fabs(best_lag * PERIOD - sum.filter_delay_s), 0.005 + 0.5 * sum.filter_delay_s);
    otf_trap_free(trap);
    otf_session_free(s);
}
END_TEST

/* The closed loop: a hand (mass, spring to where it wants the stylus, damping) pushes the
 * trapped bead into an obstacle fixed to the glass; the detector's offsets reach the
 * session `delay` ticks late. */
typedef struct loop {
    otf_session *session;
    otf_trap *trap;
    otf_test_rng rng;
    double t;
    double stylus, stylus_v;   /* mm, mm/s along x */
    double stage[3], d[3];     /* the stage; the bead's offset from the beam */
    double obstacle[3];        /* coverslip, um */
    double queued[MAX_DELAY_TICKS][4];
    int delay;
    int no_offsets;            /* the detector is off */
    long ticks;
    double energy_mJ, min_energy_mJ;  /* from the force actually sent */
    double vmax_all;                  /* the fastest the stylus went, mm/s */
    int contact;
    otf_session_output out;
} loop;

static void loop_init_with(loop *l, otf_session_options o, int delay, uint64_t seed, double gap_um) {
    int k;
    memset(l, 0, sizeof *l);
    l->rng.state = seed;
    l->trap = default_trap(seed);
    l->delay = delay;
    l->t = 100.0;
    memcpy(l->stage, start_stage, sizeof l->stage);
    OTF_ASSERT_OK(otf_session_new(&l->session, start_stage, &o));
    /* The obstacle `gap_um` ahead of the bead along x. */
    for (k = 0; k < 3; ++k) l->obstacle[k] = beam[k] - start_stage[k];
    l->obstacle[0] += R_BEAD + R_OBSTACLE + gap_um;
}

static void loop_init(loop *l, int32_t mode, double gain, int delay, uint64_t seed, double gap_um) {
    loop_init_with(l, feedback_options(mode, gain), delay, seed, gap_um);
}

/* The camera sees the bead at the beam plus its offset, every 10 ticks. */
static void loop_frame(loop *l) {
    otf_sphere bead;
    size_t known = 0;
    memset(&bead, 0, sizeof bead);
    bead.struct_size = sizeof bead;
    bead.x_px = (beam[0] + l->d[0]) / 0.2;
    bead.y_px = (beam[1] + l->d[1]) / 0.2;
    bead.radius_px = R_BEAD / 0.2;
    bead.kind = OTF_SPHERE_MOBILE;
    OTF_ASSERT_OK(otf_session_detections(&known, l->session, &bead, 1, sizeof bead, 160, 160,
                                         l->t - 0.0005, NULL));
}

/* One tick; the stylus then follows `hand` (NULL: stays at stylus_v) for a period. */
static void loop_tick(loop *l, const double *hand_target_mm) {
    otf_session_input in = input_at(l->t);
    double old_stage[3], v_stage[3];
    int j, k;
    const int slot = (int)(l->ticks % MAX_DELAY_TICKS);
    const int ready = (int)((l->ticks - l->delay) % MAX_DELAY_TICKS);
    /* The detector measures now; the session hears of it `delay` ticks later. */
    l->queued[slot][0] = l->t;
    for (k = 0; k < 3; ++k) l->queued[slot][k + 1] = l->d[k] + DETECTOR_SD * otf_test_normal(&l->rng);
    if (l->ticks >= l->delay && !l->no_offsets) {
        in.bead_offset_time_s = l->queued[ready][0];
        memcpy(in.bead_offset_um, &l->queued[ready][1], sizeof in.bead_offset_um);
        in.bead_offset_measured = 1;
    }
    in.stylus_mm[0] = l->stylus;
    in.stylus_velocity_mm_s[0] = l->stylus_v;
    if (l->ticks % 10 == 0) loop_frame(l);
    tick(&l->out, l->session, &in);
    OTF_REQUIRE(isfinite(l->out.force_N[0]) && isfinite(l->out.force_N[1]) &&
                    isfinite(l->out.force_N[2]),
                "tick %ld: the force is not finite", l->ticks);
    /* What the hand got from the device this period, at the velocity the session saw. */
    l->energy_mJ -= l->out.force_N[0] * l->stylus_v * PERIOD;
    if (fabs(l->stylus_v) > l->vmax_all) l->vmax_all = fabs(l->stylus_v);
    if (l->energy_mJ < l->min_energy_mJ) l->min_energy_mJ = l->energy_mJ;
    memcpy(old_stage, l->stage, sizeof old_stage);
    memcpy(l->stage, l->out.stage_target_um, sizeof l->stage);
    for (k = 0; k < 3; ++k) v_stage[k] = (l->stage[k] - old_stage[k]) / PERIOD;
    for (j = 0; j < SUBSTEPS; ++j) {
        double p[3], r = 0;
        OTF_ASSERT_OK(otf_trap_step(l->d, 3, l->trap, l->d, v_stage, PERIOD / SUBSTEPS));
        /* The obstacle is hard: the bead stays outside it. */
        for (k = 0; k < 3; ++k) {
            p[k] = beam[k] - l->stage[k] + l->d[k] - l->obstacle[k];
            r += p[k] * p[k];
        }
        r = sqrt(r);
        if (r < R_BEAD + R_OBSTACLE) {
            l->contact = 1;
            for (k = 0; k < 3; ++k)
                l->d[k] = l->obstacle[k] + p[k] / r * (R_BEAD + R_OBSTACLE) - (beam[k] - l->stage[k]);
        }
    }
    if (hand_target_mm != NULL) {
        /* 50 g of hand and stylus on a 0.1 N/mm spring with 0.001 N s/mm: a 7 Hz hand,
         * lightly damped (damping ratio 0.2), the hardest to keep stable. */
        const double m_kg = 0.05, k_N_mm = 0.1, b_N_s_mm = 0.001;
        for (j = 0; j < 10; ++j) {
            const double force = k_N_mm * (*hand_target_mm - l->stylus) - b_N_s_mm * l->stylus_v +
                                 l->out.force_N[0];
            l->stylus_v += force / m_kg * 1000.0 * PERIOD / 10;  /* N/kg = m/s^2 = 1000 mm/s^2 */
            l->stylus += l->stylus_v * PERIOD / 10;
        }
    } else {
        l->stylus += l->stylus_v * PERIOD;
    }
    l->t += PERIOD;
    ++l->ticks;
}

/* The camera's first frames, a steering task, and the engage. */
static void loop_engage(loop *l) {
    const double goal[3] = {0, 0, 1.925};
    int k;
    for (k = 0; k < 25; ++k) loop_tick(l, NULL);
    OTF_ASSERT_OK(otf_session_set_goal(l->session, 0, goal));
    OTF_ASSERT_OK(otf_session_engage(l->session));
    loop_tick(l, NULL);
    ck_assert(l->out.flags & OTF_TELEOP_ENGAGED);
}

static void loop_free(loop *l) {
    otf_trap_free(l->trap);
    otf_session_free(l->session);
}

static otf_session_summary loop_summary(const loop *l) {
    otf_session_summary s;
    memset(&s, 0, sizeof s);
    s.struct_size = sizeof s;
    OTF_ASSERT_OK(otf_session_get_summary(&s, l->session));
    return s;
}

/* For every gain from 0.01 to 100 N/pN and every detector delay from 0 to 5 ms: the hand
 * pushes the bead into the obstacle and holds. The session's observer never goes below
 * zero, the energy of the force actually sent stays above a small bound, and once the
 * hand holds still the force settles (no limit cycle): its spread over the last 0.5 s is
 * small. */
START_TEST(the_loop_stays_passive_across_gains_and_delays) {
    static const double gains[] = {0.01, 0.1, 1.0, 10.0, 100.0};
    size_t g;
    int delay;
    for (g = 0; g < sizeof gains / sizeof gains[0]; ++g)
        for (delay = 0; delay <= 5; delay += DELAY_STEP) {
            loop l;
            long k;
            double sum = 0, sum2 = 0, vmax = 0, xs = 0, xs2 = 0;
            otf_session_summary s;
            /* No escape cue: the force sent is then the trap channel alone. */
            otf_session_options o = feedback_options(OTF_FEEDBACK_TRAP, gains[g]);
            o.escape_cue_amplitude_N = 0;
            loop_init_with(&l, o, delay, 7 + g * 10 + (uint64_t)delay, 0.4);
            loop_engage(&l);
            for (k = 0; k < 2500; ++k) {
                /* Towards 1.5 mm of stylus (0.9 um of sphere, past the 0.4 um gap) over 0.5 s. */
                const double target = k < 500 ? 1.5 * k / 500.0 : 1.5;
                loop_tick(&l, &target);
                if (k >= 2000) {
                    sum += l.out.force_N[0];
                    sum2 += l.out.force_N[0] * l.out.force_N[0];
                    if (fabs(l.stylus_v) > vmax) vmax = fabs(l.stylus_v);
                    xs += l.stylus;
                    xs2 += l.stylus * l.stylus;
                }
            }
            s = loop_summary(&l);
            {
                const double mean = sum / 500, sd = sqrt(fmax(0, sum2 / 500 - mean * mean));
                const double x_sd = sqrt(fmax(0, xs2 / 500 - xs * xs / 250000));
                fprintf(stderr,
                        "gain %6.2f N/pN delay %d ms: observer min %.2e mJ, sent-force min "
                        "%.2e mJ, hold force %.3f +- %.4f N, stylus sd %.4f mm, |v| <= %.2f mm/s, passivity "
                        "ticks %llu, contact %d, outcome %d\n",
                        gains[g], delay, s.passivity_min_energy_mJ, l.min_energy_mJ, mean, sd,
                        x_sd, vmax, (unsigned long long)s.passivity_ticks, l.contact, s.outcome);
                /* What the step limit can keep the controller from taking out: the cap
                 * force, cut at max_force_step_N per tick, over the stylus's travel. */
                const double bound_mJ = 2.0 * 2.0 * PERIOD / (2 * 0.05) * l.vmax_all;
                ck_assert_msg(l.contact, "the bead never reached the obstacle");
                ck_assert_int_eq(s.outcome, OTF_OUTCOME_RUNNING);
                ck_assert_msg(s.passivity_min_energy_mJ >= -bound_mJ && l.min_energy_mJ >= -bound_mJ,
                              "gain %g delay %d: energy %g mJ (observer %g) below -%g mJ",
                              gains[g], delay, l.min_energy_mJ, s.passivity_min_energy_mJ, bound_mJ);
                /* The sent force is the observed channel (trap mode, no cue). */
                ck_assert_double_eq_tol(s.passivity_energy_mJ, l.energy_mJ, 1e-9 + 1e-6 * fabs(l.energy_mJ));
                ck_assert_msg(sd < 0.15 && x_sd < 0.15,
                              "gain %g delay %d: a limit cycle (force sd %g N, stylus sd %g mm)",
                              gains[g], delay, sd, x_sd);
            }
            loop_free(&l);
        }
}
END_TEST

/* The stylus drives the bead at 40 um/s (about v_max) into the obstacle. 2 ms after the
 * first contact the force the hand feels has moved against the push (-x) by more than the
 * spread of its 2 ms changes before the contact, in 19 of 20 runs; after 4 ms by five
 * times that in all 20. (The bead's own Brownian step in 1 ms, 16 nm, is a third of the
 * push's 40 nm: no filter can be sure of a contact after one sample.) */
START_TEST(a_contact_is_felt_within_two_ms) {
    int run, felt = 0, clear = 0;
    for (run = 0; run < 20; ++run) {
        loop l;
        int k, contact_tick = -1;
        double before[400], at_contact = 0, jitter = 0, change;
        loop_init(&l, OTF_FEEDBACK_BOTH, 0.4, 0, 100 + (uint64_t)run, 10.0);
        loop_engage(&l);
        l.stylus_v = 40.0 / 0.6;
        for (k = 0; k < 1000 && contact_tick < 0; ++k) {
            const int was = l.contact;
            loop_tick(&l, NULL);
            if (k < 400) before[k] = l.out.feedback_N[0];
            if (!was && l.contact) contact_tick = k, at_contact = l.out.feedback_N[0];
        }
        ck_assert_msg(contact_tick > 200, "run %d: contact at tick %d", run, contact_tick);
        for (k = 100; k + 2 < 200; ++k) jitter += pow(before[k + 2] - before[k], 2);
        jitter = sqrt(jitter / 98);
        for (k = 1; k <= 5; ++k) {
            loop_tick(&l, NULL);
            change = l.out.feedback_N[0] - at_contact;
            if (k == 2 && change < -jitter) ++felt;
            if (k == 4 && change < -5 * jitter) ++clear;
        }
        loop_free(&l);
    }
    fprintf(stderr, "contact: against the push beyond the jitter after 2 ms in %d of 20 runs, "
                    "beyond 5 x the jitter after 4 ms in %d\n", felt, clear);
    ck_assert_int_ge(felt, 19);
    ck_assert_int_eq(clear, 20);
}
END_TEST

/* Bad inputs: refused, counted, and the force stays finite. */
START_TEST(bad_feedback_inputs_are_refused) {
    otf_session_options o = feedback_options(OTF_FEEDBACK_BOTH, 0.4);
    otf_session *s = NULL;
    otf_session_output out;
    otf_session_input in;
    otf_session_summary sum;
    double offset[3] = {0.01, 0, 0};
    const double bad[3] = {NAN, 0, 0};
    otf_trap_options t;
    int k;
    o.feedback_mode = 3;
    OTF_ASSERT_FAILS(otf_session_new(&s, start_stage, &o), OTF_E_INVALID_ARG, "feedback mode");
    o.feedback_mode = OTF_FEEDBACK_TRAP;
    o.feedback_gain_N_per_pN = -1;
    OTF_ASSERT_FAILS(otf_session_new(&s, start_stage, &o), OTF_E_DOMAIN, "feedback_gain_N_per_pN");
    o.feedback_gain_N_per_pN = NAN;
    OTF_ASSERT_FAILS(otf_session_new(&s, start_stage, &o), OTF_E_INVALID_ARG, "feedback_gain_N_per_pN");
    o.feedback_gain_N_per_pN = 0.4;
    o.trap_stiffness_pN_per_um[1] = 0;
    OTF_ASSERT_FAILS(otf_session_new(&s, start_stage, &o), OTF_E_DOMAIN, "stiffness");
    o.trap_stiffness_pN_per_um[1] = 10;
    o.escape_cue_frequency_hz = 250;
    OTF_ASSERT_FAILS(otf_session_new(&s, start_stage, &o), OTF_E_DOMAIN, "max_force_step_N");
    o.escape_cue_frequency_hz = 40;
    o.escape_warning_nonlinearity = 1.0;
    OTF_ASSERT_FAILS(otf_session_new(&s, start_stage, &o), OTF_E_DOMAIN, "escape_warning_nonlinearity");
    o.escape_warning_nonlinearity = 0.1;
    o.detector_noise_um = 0;
    OTF_ASSERT_FAILS(otf_session_new(&s, start_stage, &o), OTF_E_DOMAIN, "detector_noise_um");
    o.detector_noise_um = 0.005;
    OTF_ASSERT_OK(otf_session_new(&s, start_stage, &o));

    OTF_ASSERT_FAILS(otf_session_set_feedback(s, 7, 0.4), OTF_E_INVALID_ARG, "feedback mode");
    OTF_ASSERT_FAILS(otf_session_set_feedback(s, OTF_FEEDBACK_TRAP, -0.1), OTF_E_DOMAIN, "gain");
    OTF_ASSERT_FAILS(otf_session_set_feedback(s, OTF_FEEDBACK_TRAP, INFINITY), OTF_E_INVALID_ARG, "gain");
    OTF_ASSERT_FAILS(otf_session_set_feedback(NULL, OTF_FEEDBACK_TRAP, 1), OTF_E_NULL, "session");
    OTF_ASSERT_FAILS(otf_session_bead_offset(s, bad, 100.0), OTF_E_INVALID_ARG, "not finite");
    OTF_ASSERT_FAILS(otf_session_bead_offset(s, offset, NAN), OTF_E_INVALID_ARG, "not finite");
    OTF_ASSERT_FAILS(otf_session_bead_offset(s, NULL, 100.0), OTF_E_NULL, "offset_um");

    /* A stale channel: no offset yet. */
    in = input_at(100.0);
    tick(&out, s, &in);
    ck_assert(out.flags & OTF_SESSION_TRAP_STALE);
    /* Good offsets, then NaN ones, one from the future and one older than the state. */
    for (k = 0; k < 10; ++k) {
        in = input_at(100.001 + k * PERIOD);
        in.bead_offset_measured = 1;
        in.bead_offset_time_s = in.time_s;
        memcpy(in.bead_offset_um, offset, sizeof offset);
        if (k == 3) in.bead_offset_um[2] = NAN;
        if (k == 4) in.bead_offset_time_s = in.time_s + 10;
        if (k == 5) in.bead_offset_time_s = in.time_s - 1;
        if (k == 6) in.bead_offset_um[0] = INFINITY;
        tick(&out, s, &in);
        ck_assert(isfinite(out.trap_force_pN[0]) && isfinite(out.force_N[0]));
        ck_assert(!(out.flags & OTF_SESSION_TRAP_STALE));
    }
    /* The thread-safe call: the next tick takes it. */
    offset[0] = 0.02;
    OTF_ASSERT_OK(otf_session_bead_offset(s, offset, 100.0105));
    in = input_at(100.011);
    tick(&out, s, &in);
    memset(&sum, 0, sizeof sum);
    sum.struct_size = sizeof sum;
    OTF_ASSERT_OK(otf_session_get_summary(&sum, s));
    ck_assert_uint_eq(sum.bead_offsets, 7);
    ck_assert_uint_eq(sum.bead_offsets_refused, 4 + 2);
    ck_assert(out.trap_force_pN[0] < 0);  /* the trap pulls the bead back to the beam */
    /* Stale again after bead_offset_stale_s. */
    in = input_at(100.011 + 0.05);
    tick(&out, s, &in);
    ck_assert(out.flags & OTF_SESSION_TRAP_STALE);
    ck_assert(out.trap_force_pN[0] == 0);
    /* 65 offsets between two ticks: the ring keeps 64 and counts the drop. */
    for (k = 0; k < 65; ++k) {
        const int status = otf_session_bead_offset(s, offset, 100.07 + k * 1e-5);
        ck_assert_int_eq(status, OTF_OK);
    }
    OTF_ASSERT_OK(otf_session_get_summary(&sum, s));
    ck_assert_uint_eq(sum.bead_offsets_refused, 7);
    in = input_at(100.0707);
    tick(&out, s, &in);
    OTF_ASSERT_OK(otf_session_get_summary(&sum, s));
    ck_assert_uint_eq(sum.bead_offsets, 7 + 64);

    /* The calibration of a trap model goes into the options. */
    OTF_ASSERT_OK(otf_trap_options_init(&t, sizeof t));
    t.stiffness_x_pN_per_um = 20;
    t.escape_force_pN = 8;
    OTF_ASSERT_OK(otf_session_options_from_trap(&o, &t));
    ck_assert_double_eq(o.trap_stiffness_pN_per_um[0], 20);
    ck_assert_double_eq(o.trap_escape_force_pN, 8);
    t.radius_um = -1;
    OTF_ASSERT_FAILS(otf_session_options_from_trap(&o, &t), OTF_E_DOMAIN, "radius_um");
    ck_assert_double_eq(o.trap_stiffness_pN_per_um[0], 20);
    otf_session_free(s);
}
END_TEST

/* A bead held in the nonlinear part of the trap force (0.35 um off at 10 pN/um: |K d| is
 * 0.64 of s_max, past the 0.459 where the force falls 10 % short of Hooke's) plays one
 * escape cue: the flag, one warning counted, a 40 Hz vibration of about 0.15 N in the
 * channel for 0.15 s and then none; the force stays within the cap and the step limit. */
START_TEST(the_escape_cue_plays_once_in_the_nonlinear_part) {
    loop l;
    int k, warned = 0;
    double lo = HUGE_VAL, hi = -HUGE_VAL, late_lo = HUGE_VAL, late_hi = -HUGE_VAL, previous = 0, step = 0;
    otf_session_summary s;
    loop_init(&l, OTF_FEEDBACK_TRAP, 0.4, 0, 9, 10.0);
    loop_engage(&l);
    for (k = 0; k < 600; ++k) {
        l.d[0] = -0.35, l.d[1] = 0, l.d[2] = 0;
        l.stylus_v = 0;
        loop_tick(&l, NULL);
        if (l.out.flags & OTF_SESSION_ESCAPE_WARNING) ++warned;
        if (k >= 100 && k < 400) lo = fmin(lo, l.out.feedback_N[0]), hi = fmax(hi, l.out.feedback_N[0]);
        if (k >= 450) late_lo = fmin(late_lo, l.out.feedback_N[0]), late_hi = fmax(late_hi, l.out.feedback_N[0]);
        OTF_REQUIRE(otf_test_norm(l.out.force_N) <= 2.0 + 1e-12, "tick %d: force above the cap", k);
        if (k > 0) step = fmax(step, fabs(l.out.force_N[0] - previous));
        previous = l.out.force_N[0];
    }
    s = loop_summary(&l);
    fprintf(stderr, "escape cue: swing %.3f N while it plays, %.3f N after; %d ticks flagged\n", hi - lo,
            late_hi - late_lo, warned);
    ck_assert_uint_eq(s.escape_warnings, 1);
    ck_assert_int_gt(warned, 400);
    ck_assert_double_gt(hi - lo, 0.25);        /* 2 x 0.15 N, less the samples' phase */
    ck_assert_double_lt(late_hi - late_lo, 0.05);
    ck_assert_double_le(step, 0.05 + 1e-12);
    loop_free(&l);
}
END_TEST

/* The default mode is the paper's: the same forces with and without offsets. */
START_TEST(guidance_mode_ignores_the_offsets) {
    loop a, b;
    int k;
    loop_init(&a, OTF_FEEDBACK_GUIDANCE, 0.4, 0, 5, 0.4);
    loop_init(&b, OTF_FEEDBACK_GUIDANCE, 0.4, 0, 5, 0.4);
    b.no_offsets = 1;
    loop_engage(&a);
    loop_engage(&b);
    a.stylus_v = b.stylus_v = 20;
    for (k = 0; k < 300; ++k) {
        loop_tick(&a, NULL);
        loop_tick(&b, NULL);
        ck_assert(a.out.force_N[0] == b.out.force_N[0] && a.out.feedback_N[0] == 0);
    }
    loop_free(&a);
    loop_free(&b);
}
END_TEST

static Suite *suite(void) {
    Suite *s = suite_create("feedback");
    TCase *c = tcase_create("feedback");
    tcase_set_timeout(c, 120);
    tcase_add_test(c, filtered_force_follows_the_true_mean_force);
    tcase_add_test(c, the_loop_stays_passive_across_gains_and_delays);
    tcase_add_test(c, a_contact_is_felt_within_two_ms);
    tcase_add_test(c, bad_feedback_inputs_are_refused);
    tcase_add_test(c, the_escape_cue_plays_once_in_the_nonlinear_part);
    tcase_add_test(c, guidance_mode_ignores_the_offsets);
    suite_add_tcase(s, c);
    return s;
}

int main(void) { return otf_test_run(suite()); }
