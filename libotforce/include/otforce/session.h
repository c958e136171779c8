/*
 * otforce/session.h - one rig's teleoperation session: camera frames in, the guidance
 * scene kept right, the haptic tick, escape and binding noticed, the fault policy and an
 * honest outcome (paper sections 4-8, Fig. 3; physics.md sections 1-6 and 10).
 *
 * A session owns the scene, the guidance, the stage governor, the teleop tick
 * (otforce/teleop.h, whose semantics every session tick keeps) and the sphere tracker of
 * one rig. The caller's program is scheduling and I/O: it reads the devices, calls
 * otf_session_tick() on its haptic thread and otf_session_frame() on its camera thread,
 * sends what the tick returns to the devices, and drains the events.
 *
 * Geometry, in one place (otf_session_options). The beam sits at beam_camera_um in the
 * camera frame; the stage at s carries the coverslip, so a coverslip point x appears at
 * x + s in the camera frame (teleop.h). A camera pixel is pixel_size_um in the sample.
 * The stage travel, the speed limit v_max (from an escape calibration:
 * otf_session_options_from_escape), the force cap and the damping complete it. There is
 * no default beam position: a session without one is refused (OTF_E_INVALID_ARG). The
 * default v_max is 33.92 um/s, 80 % of the paper's 42.4 um/s: 42.4 is the escape speed of
 * its beads at h/r = 1.1, so a stage at that speed frees the bead on a thermal kick, and
 * escape speeds scatter by about 20 % from ramp to ramp (physics.md sections 4 and 6). An
 * escape calibration's governor speed already carries its own margin and is used as is.
 *
 * Camera frames. Each frame comes with its exposure time on CLOCK_MONOTONIC (seconds, the
 * clock of the ticks and of the drivers) and optionally the stage position at that time.
 * Without one, the session takes the stage position at the exposure from its history: the
 * stage targets of its own ticks, corrected by the stage's measured positions (each with
 * its time, from the tick inputs) interpolated in between. Both are kept in fixed-size
 * rings written by the tick without allocating, covering at least 8 s at 1 kHz. Pixels are
 * then converted to coverslip coordinates with the stage where it was when the frame was
 * exposed, however late the frame arrives (up to max_latency_s), so a moving stage never
 * smears a sphere into ghosts. Detection, tracking and the scene update run inside:
 *   - the tracker links detections on the coverslip, where anchors stand still and free
 *     spheres drift slowly, with the trapped sphere tied to the beam;
 *   - a sphere enters the scene once seen in confirm_frames frames, with a session id
 *     (1, 2, ... never reused);
 *   - a sphere that leaves the field of view keeps its id and its last position, and gets
 *     the id back when it is seen again within reacquire_um of that position; a sphere
 *     lost inside the view (max_missed_frames without a detection) leaves the scene;
 *   - the trapped sphere (held by the beam) and the task's anchor (fixed to the glass) are
 *     never removed or moved by the camera; the anchor's position is the mean of what the
 *     camera saw of it.
 *
 * Ticks. otf_session_tick() turns a stylus sample (and buttons), the stage's measurement
 * and the devices' status into a force, a stage target and flags. It never blocks and,
 * with valid inputs, never allocates. Every tick:
 *   - counts the periods lost since the previous tick (period_s apart);
 *   - engages on otf_session_engage() or on a press of an engage button, only with a task
 *     set, no device faulted or stale, and no outcome reached;
 *   - runs the teleop tick: faults and stale devices give zero force and a held stage at
 *     once; a tick more than max_tick_gap_s late is a fault; the force changes by at most
 *     max_force_step_N per tick; the trapped sphere's centre is never wanted below its
 *     radius (as the camera measures it) above the glass, whatever the stylus does in z
 *     (OTF_TELEOP_TRAVEL_CLAMPED; physics.md section 2);
 *   - notices binding: the trapped sphere held in contact with the task's anchor (centre
 *     distance within 1 % of the sum of the radii, as otforce/metrics.h) for
 *     bind_contact_s.
 *
 * Policy. After any fault, escape or outcome the force stays zero until an explicit
 * engage: otf_session_engage() or a new press of an engage button (a button held down
 * through a fault does not count). Nothing in the library engages by itself.
 *
 * Escape. The tracker's trapped sphere must stay at the beam: when its track is seen
 * farther than trap_capture_um from the beam, or missed in escape_missed_frames frames in
 * a row, the sphere has escaped: an OTF_EVENT_ESCAPED event, and the next tick's force is
 * zero. This works on any rig, from the camera alone.
 *
 * Events (engaged, disengaged, bound, escaped, fault, cleared, sphere added, sphere lost,
 * finished) go into a bounded lock-free queue that the caller drains from any thread; a
 * full queue drops the event and counts it, and never blocks the tick.
 *
 * Outcome (otf_session_summary). The first of bound, escaped and device failure (a device
 * reported a faulted status) ends the trial: that is the outcome, and the others can no
 * longer happen, so bound and escaped exclude each other. Otherwise otf_session_finish()
 * gives time limit or interrupted; a session finished before it was ever engaged never
 * ran. The trial's measures are valid only when the outcome is bound, escaped or time
 * limit and at most max_faulted_share of the ticks since the first engage were faulted.
 *
 * Measured trap force (physics.md section 11; Pacoret et al., Opt. Express 17, 10259
 * (2009)). The bead's offset from the beam, measured by a detector (a quadrant photodiode,
 * a camera region of interest), comes with its CLOCK_MONOTONIC time in the tick input or
 * through otf_session_bead_offset() from another thread. The session:
 *   - filters it with a Kalman filter on the overdamped Langevin model of the trapped
 *     bead (state: the mean offset and the thermal excursion about it; noise from k_B T,
 *     kappa, gamma, detector_noise_um and trap_force_drift_pN_per_sqrt_s), which removes the
 *     Brownian force of sd sqrt(k_B T kappa) and reports its delay (filter_delay_s);
 *   - turns the mean offset into the trap's restoring force with the model of
 *     physics.md section 6 (otforce/trap.h: Hooke near the centre, falling off beyond the
 *     escape force), from the calibration in the options (otf_session_options_from_trap);
 *   - scales it by feedback_gain_N_per_pN and passes it through a time-domain passivity
 *     observer and controller (Hannaford and Ryu, IEEE Trans. Robot. Autom. 18(1), 2002):
 *     the energy the trap channel has put into the hand never exceeds what the hand put
 *     in, whatever the gain and the detector's delay;
 *   - plays the escape cue (escape_cue_amplitude_N at escape_cue_frequency_hz for
 *     escape_cue_duration_s, along the offset) when the offset enters the nonlinear part
 *     of the trap force, once per entry;
 *   - adds the result to the guidance (OTF_FEEDBACK_BOTH) or shows it alone
 *     (OTF_FEEDBACK_TRAP); the total is then saturated at force_max_N and step-limited as
 *     every tick is. OTF_FEEDBACK_GUIDANCE (the default) is the paper, unchanged.
 * An offset that is not finite, or older than one already taken, is refused and counted;
 * without an offset newer than bead_offset_stale_s the trap channel is zero
 * (OTF_SESSION_TRAP_STALE).
 *
 * Ownership (common.h): the session owns its scene, guidance, governor, teleop and
 * tracker; otf_session_scene() hands out a reference to the scene.
 *
 * Thread safety: otf_session_tick() on one thread (the haptic loop); otf_session_frame()
 * and otf_session_detections() on one thread (the camera loop); every other call from any
 * thread, at any time.
 */
#ifndef OTFORCE_SESSION_H
#define OTFORCE_SESSION_H

#include "otforce/calibration.h"
#include "otforce/common.h"
#include "otforce/governor.h"
#include "otforce/scene.h"
#include "otforce/teleop.h"
#include "otforce/trap.h"
#include "otforce/vision.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The outcome of a session (otf_session_summary.outcome). */
typedef enum otf_session_outcome {
    OTF_OUTCOME_RUNNING = 0,        /* not finished, no outcome reached yet */
    OTF_OUTCOME_NEVER_RAN = 1,      /* finished before the first engage */
    OTF_OUTCOME_BOUND = 2,          /* the trapped sphere bound to the anchor */
    OTF_OUTCOME_ESCAPED = 3,        /* the trapped sphere left the trap */
    OTF_OUTCOME_TIME_LIMIT = 4,     /* finished at the time limit */
    OTF_OUTCOME_DEVICE_FAILURE = 5, /* a device faulted (failed_device, failed_status) */
    OTF_OUTCOME_INTERRUPTED = 6     /* finished early: a signal, or the operator quit */
} otf_session_outcome;

/* Why otf_session_finish() ends a session that has reached no outcome of its own. */
typedef enum otf_session_finish_reason {
    OTF_FINISH_TIME_LIMIT = 1,
    OTF_FINISH_INTERRUPTED = 2
} otf_session_finish_reason;

/* Bits of otf_session_summary.invalid_reasons: why the trial measures must not be used. */
typedef enum otf_session_invalid {
    OTF_INVALID_FAULTED_SHARE = 1, /* more than max_faulted_share of the ticks faulted */
    OTF_INVALID_DEVICE_LOST = 2,   /* a device failed */
    OTF_INVALID_INTERRUPTED = 4,   /* finished early */
    OTF_INVALID_NEVER_RAN = 8,     /* never engaged */
    OTF_INVALID_RUNNING = 16       /* not finished yet */
} otf_session_invalid;

/* Bits of otf_session_output.flags beside the otf_teleop_flag bits (1-32). */
typedef enum otf_session_flag {
    OTF_SESSION_LATE = 64,           /* periods were lost before this tick */
    OTF_SESSION_ESCAPED = 128,       /* the trapped sphere has escaped */
    OTF_SESSION_BOUND = 256,         /* the trapped sphere is bound */
    OTF_SESSION_FINISHED = 512,      /* the session has an outcome: zero force from now on */
    OTF_SESSION_NO_TASK = 1024,      /* no task yet: held, nothing to engage */
    OTF_SESSION_TRAP_STALE = 2048,   /* trap feedback on, but no bead offset newer than
                                        bead_offset_stale_s: the trap channel is zero */
    OTF_SESSION_ESCAPE_WARNING = 4096, /* the offset is in the trap's nonlinear part: the
                                          escape cue plays */
    OTF_SESSION_PASSIVITY = 8192     /* the passivity controller removed energy this tick */
} otf_session_flag;

/* What the operator feels (otf_session_options.feedback_mode; Measured trap force, above). */
typedef enum otf_feedback_mode {
    OTF_FEEDBACK_GUIDANCE = 0, /* the paper's guidance only (field, fixture, drag) */
    OTF_FEEDBACK_TRAP = 1,     /* the measured trap force only (Pacoret et al. 2009) */
    OTF_FEEDBACK_BOTH = 2      /* guidance + gain * trap force */
} otf_feedback_mode;

typedef enum otf_session_event_kind {
    OTF_EVENT_ENGAGED = 1,      /* force on (re-indexed at the stylus) */
    OTF_EVENT_DISENGAGED = 2,   /* the clutch */
    OTF_EVENT_BOUND = 3,        /* sphere_id bound to the anchor */
    OTF_EVENT_ESCAPED = 4,      /* sphere_id left the trap */
    OTF_EVENT_FAULT = 5,        /* device (otf_teleop_fault bit) faulted with status;
                                   OTF_E_TIMEOUT for a stale device or a late tick */
    OTF_EVENT_CLEARED = 6,      /* the device's fault has gone; force returns on engage */
    OTF_EVENT_SPHERE_ADDED = 7, /* sphere_id entered the scene */
    OTF_EVENT_SPHERE_LOST = 8,  /* sphere_id left the scene (lost inside the view) */
    OTF_EVENT_FINISHED = 9      /* the session reached its outcome (status: the outcome) */
} otf_session_event_kind;

/* Bits of otf_session_spheres' out_flags. */
typedef enum otf_session_sphere_flag {
    OTF_SPHERE_IN_VIEW = 1, /* inside the camera's field of view at the last frame */
    OTF_SPHERE_SEEN = 2,    /* detected in the last frame */
    OTF_SPHERE_HELD = 4     /* the trapped sphere or the task's anchor: never removed */
} otf_session_sphere_flag;

/* Append-only; see common.h. */
typedef struct otf_session_options {
    uint32_t struct_size;
    int32_t engage_buttons;           /* button bits whose press engages; default 1 */
    double beam_camera_um[3];         /* the beam in the camera frame; required (NaN) */
    double pixel_size_um;             /* physics.md section 2: 0.200 */
    double um_per_mm;                 /* stylus scale, physics.md section 2: 0.6 */
    double travel_min_um[3];          /* stage travel (the stage reports it); 0, 0, 0 */
    double travel_max_um[3];          /* 80, 80, 80 */
    double max_speed_um_s;            /* v_max; 33.92, 80 % of the paper's escape speed
                                         (Geometry, above), or a calibration's
                                         (otf_session_options_from_escape) */
    double force_max_N;               /* force cap; 2 */
    double damping_N_s_per_mm;        /* drag display; the paper's 2 N / 70 mm/s */
    double device_max_damping_N_s_per_mm; /* the damping is clamped to this; 0.005 */
    double haptic_stale_s;            /* teleop.h: 0.005 */
    double stage_stale_s;             /* 0.25 */
    double camera_stale_s;            /* newest frame's exposure older than this: 0.5 */
    double period_s;                  /* the haptic loop's period; 0.001 */
    double max_force_step_N;          /* teleop.h: 0.05 */
    double max_tick_gap_s;            /* teleop.h: 0.05 */
    double max_faulted_share;         /* trial invalid above this share; 0.05 */
    double bind_contact_s;            /* contact with the anchor that binds; 0.05 */
    double max_latency_s;             /* frames exposed longer ago are refused; 1.0 */
    double trap_capture_um;           /* the trapped sphere stays this close to the beam;
                                         1.0 */
    double reacquire_um;              /* a sphere back in view within this keeps its id;
                                         2.0 */
    int32_t confirm_frames;           /* frames before a sphere enters the scene; 2 */
    int32_t escape_missed_frames;     /* frames without the trapped sphere: escaped; 2 */
    int32_t max_missed_frames;        /* frames before a sphere is lost; 5 */
    int32_t reserved0;                /* zero */
    /* Measured trap force (above), appended in 0.x: */
    int32_t feedback_mode;            /* otf_feedback_mode; OTF_FEEDBACK_GUIDANCE */
    int32_t reserved1;                /* zero */
    double feedback_gain_N_per_pN;    /* g: hand force per pN on the bead, >= 0; 0.4 */
    double trap_stiffness_pN_per_um[3]; /* kappa x, y, z of a calibration; 10, 10, 2.5 */
    double trap_escape_force_pN;      /* the escape force of a calibration; 3.3 */
    double trap_radius_um;            /* the bead, for its drag gamma; 1.75 */
    double trap_temperature_c;        /* for k_B T and the viscosity; 20 */
    double trap_height_um;            /* bead centre above the glass, 0 = bulk; 0 */
    double detector_noise_um;         /* the offset's measurement noise (sd); 0.005 */
    double trap_force_drift_pN_per_sqrt_s; /* the mean force's random walk in the filter:
                                         its bandwidth and delay (physics.md section 11); 1 */
    double bead_offset_stale_s;       /* an offset older than this is not used; 0.02 */
    double escape_warning_nonlinearity; /* the cue starts where the force falls this
                                           fraction short of kappa x; 0.1 */
    double escape_cue_amplitude_N;    /* the cue's amplitude; 0.15 */
    double escape_cue_frequency_hz;   /* its frequency; 40 */
    double escape_cue_duration_s;     /* its length; 0.15 */
} otf_session_options;

/* One tick's input. A zeroed struct (with struct_size and time_s set) means: stylus at the
 * origin, fresh readings, no measurement, every device healthy. */
typedef struct otf_session_input {
    uint32_t struct_size;
    int32_t buttons;                  /* the haptic device's button bits */
    double time_s;                    /* CLOCK_MONOTONIC, seconds */
    double stylus_mm[3];
    double stylus_velocity_mm_s[3];
    double haptic_age_s;              /* age of the stylus sample */
    double stage_age_s;               /* age of the stage's last acknowledged command */
    double stage_measured_um[3];      /* the stage's newest measured position, ... */
    double stage_measured_age_s;      /* ... its age (time_s minus its timestamp) ... */
    int32_t stage_measured;           /* ... and 1 if the two fields above hold one */
    int32_t haptic_status;            /* OTF_OK, or the status that faulted the device */
    int32_t stage_status;
    int32_t camera_status;
    /* Measured trap force, appended in 0.x: the bead's offset from the beam (um, x and y
     * on the glass, z up the beam) measured at bead_offset_time_s (CLOCK_MONOTONIC) when
     * bead_offset_measured is 1 (otf_session_bead_offset() is the other way in). */
    double bead_offset_um[3];
    double bead_offset_time_s;
    int32_t bead_offset_measured;
    int32_t reserved0;                /* zero */
} otf_session_input;

typedef struct otf_session_output {
    uint32_t struct_size;
    uint32_t flags;                   /* otf_teleop_flag and otf_session_flag bits */
    double force_N[3];                /* send to the haptic device */
    double stage_target_um[3];        /* send to the stage stream */
    double trapped_um[3];             /* the trapped sphere's commanded position */
    double field_N[3];                /* the guidance components, for the trial log */
    double fixture_N[3];
    double drag_N[3];
    uint64_t lost_periods;            /* periods lost just before this tick */
    /* Measured trap force, appended in 0.x (zero in OTF_FEEDBACK_GUIDANCE): */
    double trap_force_pN[3];          /* the filtered optical force on the bead */
    double feedback_N[3];             /* the trap channel added to the guidance: gain x
                                         the reaction -trap_force_pN plus the escape cue,
                                         before the saturation, the step limit and the
                                         passivity controller shaped force_N */
} otf_session_output;

typedef struct otf_session_event {
    uint32_t struct_size;
    int32_t kind;                     /* otf_session_event_kind */
    int32_t device;                   /* otf_teleop_fault bit (fault, cleared), else 0 */
    int32_t status;                   /* otf_status (fault), the outcome (finished), or 0 */
    int32_t sphere_id;                /* the sphere concerned, or 0 */
    int32_t reserved0;
    double time_s;                    /* tick time, or exposure time for camera events */
    uint64_t sequence;                /* 1, 2, ... in order; a gap is a dropped event */
} otf_session_event;

typedef struct otf_session_summary {
    uint32_t struct_size;
    int32_t outcome;                  /* otf_session_outcome */
    int32_t valid;                    /* 1: the trial measures may be used */
    uint32_t invalid_reasons;         /* otf_session_invalid bits */
    int32_t failed_device;            /* device failure: the otf_teleop_fault bit, else 0 */
    int32_t failed_status;            /* and the status it reported */
    int32_t trapped_id;               /* the task's spheres (0 without a task) */
    int32_t anchor_id;
    uint64_t ticks;                   /* every tick */
    uint64_t trial_ticks;             /* ticks since the first engage */
    uint64_t faulted_ticks;           /* of those, ticks with a fault */
    uint64_t lost_periods;            /* haptic periods without a tick */
    uint64_t late_ticks;              /* ticks after lost periods */
    uint64_t step_limited_ticks;      /* ticks whose force change was limited */
    uint64_t frames;                  /* camera frames used */
    uint64_t frames_refused;          /* refused (exposure outside the stage history...) */
    uint64_t events_dropped;          /* events the full queue could not take */
    double first_engage_s;            /* time of the first engage; NaN if none */
    double outcome_s;                 /* time of the outcome; NaN while running */
    double last_tick_s;               /* NaN before the first tick */
    double faulted_share;             /* faulted_ticks / trial_ticks (0 without any) */
    double max_faulted_share;         /* the limit applied */
    double max_force_step_N;          /* the largest force change between two ticks */
    double max_tick_gap_s;            /* the longest time between two ticks */
    /* Measured trap force, appended in 0.x: */
    uint64_t bead_offsets;            /* offsets the filter took */
    uint64_t bead_offsets_refused;    /* not finite, or older than the filter's state */
    uint64_t passivity_ticks;         /* ticks the passivity controller acted */
    uint64_t escape_warnings;         /* times the offset entered the nonlinear part */
    double filter_delay_s;            /* the filter's steady-state delay (lag of its
                                         impulse response) at period_s; physics.md 11 */
    double filter_noise_pN;           /* the steady-state sd of the force estimate (x) */
    double brownian_force_pN;         /* sqrt(k_B T kappa_x), what the filter removes */
    double passivity_energy_mJ;       /* the observer's energy now (N mm) */
    double passivity_min_energy_mJ;   /* its lowest value: never below zero */
} otf_session_summary;

typedef struct otf_session otf_session;

OTF_API int otf_session_options_init(otf_session_options *opts, uint32_t struct_size);

/* The speed limit and the damping of an escape calibration (calibration.h): v_max =
 * governor_velocity_um_s, damping = haptic_damping_Ns_per_mm. A calibration that did not
 * converge, or that gives a non-positive speed, is refused (OTF_E_DOMAIN) and changes
 * nothing. The rest of *opts is kept. */
OTF_API int otf_session_options_from_escape(otf_session_options *opts,
                                            const otf_escape_result *escape);

/* The trap calibration of a trap model (otforce/trap.h; from an escape calibration through
 * otf_escape_trap_options): stiffness, escape force, radius, temperature and height. A trap
 * the model refuses is refused (and changes nothing). The rest of *opts is kept. */
OTF_API int otf_session_options_from_trap(otf_session_options *opts,
                                          const otf_trap_options *trap);

/* The same speed limit for a governor of one's own. */
OTF_API int otf_governor_options_from_escape(otf_governor_options *opts,
                                             const otf_escape_result *escape);

/* A session with the stage at stage_um (inside the travel), disengaged, with an empty
 * scene. opts must set beam_camera_um; NULL options are refused for the same reason. */
OTF_API int otf_session_new(otf_session **out, const double stage_um[3],
                            const otf_session_options *opts);

/* otf_session_new() with the geometry as arguments, every other option at its default
 * (LabVIEW). */
OTF_API int otf_session_new_flat(otf_session **out, const double stage_um[3],
                                 const double beam_camera_um[3], double pixel_size_um,
                                 const double travel_min_um[3], const double travel_max_um[3],
                                 double max_speed_um_s, double force_max_N,
                                 double damping_N_s_per_mm);

OTF_API void otf_session_free(otf_session *session);

OTF_API int otf_session_get_options(otf_session_options *opts, const otf_session *session);

/* One camera frame (vision.h frame rules) exposed at exposure_time_s, with the stage at
 * stage_um then (NULL or NaN: from the session's history). Detects, tracks and updates the
 * scene; writes the number of spheres the session knows. A frame the session cannot place
 * (exposure outside the stage history or older than max_latency_s) is refused with
 * OTF_E_DOMAIN and changes nothing. */
OTF_API int otf_session_frame(size_t *out_count, otf_session *session, const void *pixels,
                              int32_t width, int32_t height, size_t stride_bytes,
                              int32_t pixel_format, double exposure_time_s,
                              const double *stage_um);

/* otf_session_frame() for a contiguous 8-bit or 16-bit frame (LabVIEW: a 2-D array of
 * height rows of width pixels, pixel_count = width * height); stage_um NaN to use the
 * history. */
OTF_API int otf_session_frame_gray8(size_t *out_count, otf_session *session,
                                    const uint8_t *pixels, size_t pixel_count, int32_t width,
                                    int32_t height, double exposure_time_s,
                                    const double stage_um[3]);
OTF_API int otf_session_frame_gray16(size_t *out_count, otf_session *session,
                                     const uint16_t *pixels, size_t pixel_count, int32_t width,
                                     int32_t height, double exposure_time_s,
                                     const double stage_um[3]);

/* otf_session_frame() from detections made elsewhere (camera pixels: x_px, y_px,
 * radius_px, kind of each record) in a frame of width x height pixels. */
OTF_API int otf_session_detections(size_t *out_count, otf_session *session,
                                   const otf_sphere *spheres, size_t count, uint32_t sphere_size,
                                   int32_t width, int32_t height, double exposure_time_s,
                                   const double *stage_um);

/* The same with the detections as arrays of count values each (LabVIEW). */
OTF_API int otf_session_detections_flat(size_t *out_count, otf_session *session,
                                        const double *x_px, const double *y_px,
                                        const double *radius_px, const int32_t *kind,
                                        size_t count, int32_t width, int32_t height,
                                        double exposure_time_s, const double stage_um[3]);

/* The task: bind sphere trapped_id (0: the sphere the beam holds) to anchor anchor_id at
 * angles_deg (count > 0 binding angles, physics.md section 5), steering to site index
 * `site`. The trapped sphere must be the one the beam holds, and the anchor an anchor in
 * the scene. */
OTF_API int otf_session_set_binding(otf_session *session, int32_t trapped_id,
                                    int32_t anchor_id, const double *angles_deg, size_t count,
                                    size_t site);

/* The task: steer sphere trapped_id (0: the one the beam holds) to goal_um, which must lie
 * where the stage can take the sphere (the travel seen through the beam). No binding. */
OTF_API int otf_session_set_goal(otf_session *session, int32_t trapped_id,
                                 const double goal_um[3]);

/* Asks the next tick to engage (the operator's explicit engage; see Policy). Refused with
 * OTF_E_FAULTED once the session has an outcome and OTF_E_INVALID_ARG without a task. */
OTF_API int otf_session_engage(otf_session *session);

/* The clutch: from the next tick, zero force and a held stage until an engage. */
OTF_API int otf_session_disengage(otf_session *session);

/* One tick. Always writes *out (zero force and the stage held on any error), except for a
 * NULL out or an out->struct_size it cannot read. */
OTF_API int otf_session_tick(otf_session_output *out, otf_session *session,
                             const otf_session_input *in);

/* Where otf_session_tick_flat() puts each part of the output. */
typedef enum otf_session_flat {
    OTF_SESSION_FLAT_FORCE = 0,         /* force_N, 3 values */
    OTF_SESSION_FLAT_STAGE_TARGET = 3,  /* stage_target_um, 3 values */
    OTF_SESSION_FLAT_TRAPPED = 6,       /* trapped_um, 3 values */
    OTF_SESSION_FLAT_FIELD = 9,         /* field_N, 3 values */
    OTF_SESSION_FLAT_FIXTURE = 12,      /* fixture_N, 3 values */
    OTF_SESSION_FLAT_DRAG = 15,         /* drag_N, 3 values */
    OTF_SESSION_FLAT_LOST_PERIODS = 18, /* lost_periods */
    OTF_SESSION_FLAT_COUNT = 19,        /* the array length out_capacity must reach */
    OTF_SESSION_FLAT_TRAP_FORCE = 19,   /* trap_force_pN, 3 values, and ... */
    OTF_SESSION_FLAT_FEEDBACK = 22,     /* ... feedback_N, 3 values: written only when ... */
    OTF_SESSION_FLAT_FEEDBACK_COUNT = 25 /* ... out_capacity reaches this */
} otf_session_flat;

/* otf_session_tick() with the fields of otf_session_input as arguments, in its order, and
 * the output as OTF_SESSION_FLAT_COUNT doubles plus the flags. The same safety rule; a
 * NULL output or out_capacity below OTF_SESSION_FLAT_COUNT write nothing. */
OTF_API int otf_session_tick_flat(double *out_values, size_t out_capacity, uint32_t *out_flags,
                                  otf_session *session, int32_t buttons, double time_s,
                                  const double stylus_mm[3],
                                  const double stylus_velocity_mm_s[3], double haptic_age_s,
                                  double stage_age_s, const double stage_measured_um[3],
                                  double stage_measured_age_s, int32_t stage_measured,
                                  int32_t haptic_status, int32_t stage_status,
                                  int32_t camera_status);

/* A measured bead offset (um, from the beam) at time_s (CLOCK_MONOTONIC), from a thread of
 * its own (a camera region of interest): the next tick takes it, as it takes the tick
 * input's. Never blocks; at most 64 wait between two ticks (older ones are dropped and
 * counted as refused). Not finite: OTF_E_INVALID_ARG. Callable from one thread at a time. */
OTF_API int otf_session_bead_offset(otf_session *session, const double offset_um[3],
                                    double time_s);

/* Changes what the operator feels from the next tick: mode (otf_feedback_mode) and gain
 * (N per pN, >= 0, finite). Any thread. A bad mode or gain is refused and changes nothing. */
OTF_API int otf_session_set_feedback(otf_session *session, int32_t mode,
                                     double gain_N_per_pN);

/* Takes up to capacity events off the queue, oldest first, into out (records of
 * event_size bytes, vision.h record rules); writes how many. */
OTF_API int otf_session_events(otf_session_event *out, size_t capacity, size_t *out_count,
                               otf_session *session, uint32_t event_size);

/* The same into arrays of capacity values each (LabVIEW); any output may be NULL. */
OTF_API int otf_session_events_flat(int32_t *out_kind, int32_t *out_device, int32_t *out_status,
                                    int32_t *out_sphere_id, double *out_time_s, size_t capacity,
                                    size_t *out_count, otf_session *session);

/* Ends the session for `reason` (otf_session_finish_reason) unless it already has an
 * outcome; from the next tick on, zero force and a held stage. Finishing twice keeps the
 * first. */
OTF_API int otf_session_finish(otf_session *session, int32_t reason);

/* The outcome and the counts so far. */
OTF_API int otf_session_get_summary(otf_session_summary *out, const otf_session *session);

/* Where otf_session_get_summary_flat() puts each field; every value is a double. */
typedef enum otf_session_summary_flat {
    OTF_SUMMARY_FLAT_OUTCOME = 0,
    OTF_SUMMARY_FLAT_VALID = 1,
    OTF_SUMMARY_FLAT_INVALID_REASONS = 2,
    OTF_SUMMARY_FLAT_FAILED_DEVICE = 3,
    OTF_SUMMARY_FLAT_FAILED_STATUS = 4,
    OTF_SUMMARY_FLAT_TRAPPED_ID = 5,
    OTF_SUMMARY_FLAT_ANCHOR_ID = 6,
    OTF_SUMMARY_FLAT_TICKS = 7,
    OTF_SUMMARY_FLAT_TRIAL_TICKS = 8,
    OTF_SUMMARY_FLAT_FAULTED_TICKS = 9,
    OTF_SUMMARY_FLAT_LOST_PERIODS = 10,
    OTF_SUMMARY_FLAT_LATE_TICKS = 11,
    OTF_SUMMARY_FLAT_STEP_LIMITED_TICKS = 12,
    OTF_SUMMARY_FLAT_FRAMES = 13,
    OTF_SUMMARY_FLAT_FRAMES_REFUSED = 14,
    OTF_SUMMARY_FLAT_EVENTS_DROPPED = 15,
    OTF_SUMMARY_FLAT_FIRST_ENGAGE = 16,
    OTF_SUMMARY_FLAT_OUTCOME_TIME = 17,
    OTF_SUMMARY_FLAT_LAST_TICK = 18,
    OTF_SUMMARY_FLAT_FAULTED_SHARE = 19,
    OTF_SUMMARY_FLAT_MAX_FAULTED_SHARE = 20,
    OTF_SUMMARY_FLAT_MAX_FORCE_STEP = 21,
    OTF_SUMMARY_FLAT_MAX_TICK_GAP = 22,
    OTF_SUMMARY_FLAT_COUNT = 23
} otf_session_summary_flat;

/* Where otf_session_get_feedback_flat() puts the summary's measured-force fields. */
typedef enum otf_session_feedback_flat {
    OTF_FEEDBACK_FLAT_BEAD_OFFSETS = 0,
    OTF_FEEDBACK_FLAT_BEAD_OFFSETS_REFUSED = 1,
    OTF_FEEDBACK_FLAT_PASSIVITY_TICKS = 2,
    OTF_FEEDBACK_FLAT_ESCAPE_WARNINGS = 3,
    OTF_FEEDBACK_FLAT_FILTER_DELAY = 4,
    OTF_FEEDBACK_FLAT_FILTER_NOISE = 5,
    OTF_FEEDBACK_FLAT_BROWNIAN_FORCE = 6,
    OTF_FEEDBACK_FLAT_PASSIVITY_ENERGY = 7,
    OTF_FEEDBACK_FLAT_PASSIVITY_MIN_ENERGY = 8,
    OTF_FEEDBACK_FLAT_COUNT = 9
} otf_session_feedback_flat;

OTF_API int otf_session_get_feedback_flat(double *out_values, size_t out_capacity,
                                          const otf_session *session);

OTF_API int otf_session_get_summary_flat(double *out_values, size_t out_capacity,
                                     const otf_session *session);

/* Attaches the driver's message to a device's fault (the outcome's message names it).
 * device is an otf_teleop_fault bit; message is copied (at most 255 bytes kept). */
OTF_API int otf_session_set_device_message(otf_session *session, int32_t device,
                                           const char *message);

/* The outcome in words, snprintf-style: "bound", "device failure: stage: <message>" ... */
OTF_API int otf_session_outcome_copy(char *buf, size_t buf_len, const otf_session *session);

/* The spheres the session knows, sorted by id: ids, otf_role, centres (xyz, um, coverslip),
 * radii (um) and otf_session_sphere_flag bits, capacity values each (points for
 * out_xyz_um); any output array may be NULL. */
OTF_API int otf_session_spheres(int32_t *out_ids, int32_t *out_roles, double *out_xyz_um,
                                double *out_radius_um, int32_t *out_flags, size_t capacity,
                                size_t *out_count, const otf_session *session);

/* A new reference to the session's scene (for otf_scene_binding_sites, otf_metrics_trial):
 * read it, free it; edit it only through the session. */
OTF_API int otf_session_scene(otf_scene **out, const otf_session *session);

/* Where the session places the stage at time_s (the history of Camera frames, above). */
OTF_API int otf_session_stage_at(double *out_stage_um, const otf_session *session,
                                 double time_s);

OTF_API int otf_session_last_error_copy(char *buf, size_t buf_len, const otf_session *session);

#ifdef __cplusplus
}
#endif

#endif /* OTFORCE_SESSION_H */
