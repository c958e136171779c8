/*
 * otforce/teleop.h - one haptic tick of the teleoperation loop (paper section 6;
 * physics.md sections 2-5). otforce/session.h runs a whole rig on top of it.
 *
 * Geometry. The beam and the camera are fixed; the stage moves the coverslip. With the
 * stage at s (um), a point x of the coverslip (sample frame) appears at x + s in the camera
 * frame, and the trapped sphere, held at the beam's camera position c_beam, sits at
 * x_trapped = c_beam - s on the coverslip. The operator steers the sphere: the stylus
 * displacement since engaging, scaled to the sample (0.6 um per mm by default), moves
 * x_trapped, so the stage target is c_beam - x_wanted. c_beam has no default: a wrong one
 * puts the sphere below the glass, where the field pushes with the full force cap, so
 * otf_teleop_new refuses options that do not set it (OTF_E_INVALID_ARG).
 *
 * Each tick:
 *   1. checks the devices and the loop: a fault bit, a reading older than its limit, or a
 *      tick more than max_tick_gap_s after the previous one is a fault;
 *   2. on a fault: zero force and the stage held where it was commanded last, this very
 *      tick (OTF_TELEOP_FAULTED); the loop stays faulted until otf_teleop_engage();
 *   3. otherwise: the stylus gives the wanted sphere position; the speed governor turns it
 *      into the stage command (never faster than v_max, never outside the travel, a late
 *      tick moving no further than one on time); the guidance force is evaluated at the
 *      sphere's commanded position with the stylus velocity, ramped in after engaging and
 *      saturated; and the force sent changes by at most max_force_step_N from the previous
 *      tick's, however late this tick is (OTF_TELEOP_STEP_LIMITED). Only a fault or the
 *      clutch drops the force at once, to zero.
 * Nothing depends on the tick's lateness except through the governor's capped dt and the
 * step limit, so a late tick never makes up for lost time with a jump in force or position.
 *
 * Ownership: the teleop keeps its guidance and governor alive (common.h), so they may be
 * freed before it; it uses them, so no other thread may use them while it lives.
 *
 * Thread safety: one handle per thread (the haptic thread).
 */
#ifndef OTFORCE_TELEOP_H
#define OTFORCE_TELEOP_H

#include "otforce/common.h"
#include "otforce/frames.h"
#include "otforce/governor.h"
#include "otforce/guidance.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Faults the caller reports in otf_teleop_input.faults (bits). */
typedef enum otf_teleop_fault {
    OTF_TELEOP_FAULT_HAPTIC = 1, /* the haptic device failed this tick */
    OTF_TELEOP_FAULT_STAGE = 2,  /* the stage failed (timeout, error reply, unplugged) */
    OTF_TELEOP_FAULT_CAMERA = 4, /* the camera or the tracker failed */
    OTF_TELEOP_FAULT_LOOP = 8    /* the tick came more than max_tick_gap_s after the last
                                    (set by the tick itself; the caller need not) */
} otf_teleop_fault;

/* Bits of otf_teleop_output.flags. */
typedef enum otf_teleop_flag {
    OTF_TELEOP_ENGAGED = 1,        /* guidance engaged (not clutched) */
    OTF_TELEOP_FAULTED = 2,        /* a fault or stale device: zero force, stage held */
    OTF_TELEOP_SATURATED = 4,      /* the force was capped */
    OTF_TELEOP_SPEED_LIMITED = 8,  /* the governor slowed the stage */
    OTF_TELEOP_TRAVEL_CLAMPED = 16, /* the wanted position lay outside the stage travel */
    OTF_TELEOP_STEP_LIMITED = 32   /* the force changed by max_force_step_N, not more */
} otf_teleop_flag;

typedef struct otf_teleop_options {
    uint32_t struct_size;
    double beam_camera_um[3];     /* c_beam: where the beam sits in the camera frame;
                                     required (default NaN: refused) */
    double haptic_stale_s;        /* a stylus reading older than this is a fault; 0.005 */
    double stage_stale_s;         /* likewise for the stage's position; 0.25 */
    double camera_stale_s;        /* likewise for the camera's newest frame; 0.5 */
    double max_force_step_N;      /* largest change of the force from one tick to the next;
                                     0.05 (2 N in 40 ticks) */
    double max_tick_gap_s;        /* a tick later than this after the previous one is a
                                     fault; 0.05 (50 periods of the 1 kHz loop) */
} otf_teleop_options;

typedef struct otf_teleop_input {
    uint32_t struct_size;
    uint32_t faults;              /* otf_teleop_fault bits */
    double time_s;                /* monotonic clock */
    double stylus_mm[3];          /* haptic frame */
    double stylus_velocity_mm_s[3];
    double haptic_age_s;          /* age of each device's newest good reading */
    double stage_age_s;
    double camera_age_s;
} otf_teleop_input;

typedef struct otf_teleop_output {
    uint32_t struct_size;
    uint32_t flags;               /* otf_teleop_flag bits */
    double force_N[3];            /* send to the haptic device */
    double stage_target_um[3];    /* send to the stage stream */
    double trapped_um[3];         /* the sphere's commanded position, sample frame */
    double field_N[3];            /* the guidance components, for the trial log */
    double fixture_N[3];
    double drag_N[3];
} otf_teleop_output;

typedef struct otf_teleop otf_teleop;

OTF_API int otf_teleop_options_init(otf_teleop_options *opts, uint32_t struct_size);

/* A teleoperation tick over `guidance` and `governor` (both kept alive by the teleop) with
 * the scale of `frames`. The governor's position is the stage's current command. opts
 * must set beam_camera_um; NULL options are refused for the same reason. */
OTF_API int otf_teleop_new(otf_teleop **out, otf_guidance *guidance, otf_governor *governor,
                           const otf_frames *frames, const otf_teleop_options *opts);

/* otf_teleop_new() for callers that cannot pass structs (LabVIEW): the beam position as an
 * argument, every other option at its default. */
OTF_API int otf_teleop_new_flat(otf_teleop **out, otf_guidance *guidance,
                                otf_governor *governor, const otf_frames *frames,
                                const double beam_camera_um[3]);
OTF_API void otf_teleop_free(otf_teleop *teleop);

/* Engages at stylus_mm and time_s: the stylus origin is re-indexed there, so the sphere
 * does not jump, the force ramps in, and any fault is cleared. */
OTF_API int otf_teleop_engage(otf_teleop *teleop, const double stylus_mm[3], double time_s);

/* The clutch: zero force and a held stage until the next engage. */
OTF_API int otf_teleop_disengage(otf_teleop *teleop);

/* One tick. Always writes *out; on any error the force is zero and the stage held. */
OTF_API int otf_teleop_tick(otf_teleop_output *out, otf_teleop *teleop,
                            const otf_teleop_input *in);

/* Where otf_teleop_tick_flat() puts each part of a tick's output in its array. */
typedef enum otf_teleop_flat {
    OTF_TELEOP_FLAT_FORCE = 0,         /* force_N, 3 values */
    OTF_TELEOP_FLAT_STAGE_TARGET = 3,  /* stage_target_um, 3 values */
    OTF_TELEOP_FLAT_TRAPPED = 6,       /* trapped_um, 3 values */
    OTF_TELEOP_FLAT_FIELD = 9,         /* field_N, 3 values */
    OTF_TELEOP_FLAT_FIXTURE = 12,      /* fixture_N, 3 values */
    OTF_TELEOP_FLAT_DRAG = 15,         /* drag_N, 3 values */
    OTF_TELEOP_FLAT_COUNT = 18         /* the array length out_capacity must reach */
} otf_teleop_flat;

/* otf_teleop_tick() for callers that cannot pass structs (LabVIEW, bindings/labview): the
 * fields of otf_teleop_input as arguments, in its order, and the output written as
 * OTF_TELEOP_FLAT_COUNT doubles at the otf_teleop_flat offsets plus the otf_teleop_flag
 * bits. The same tick and the same safety rule: on any error the force is zero and the
 * stage held, except for a NULL output or out_capacity below OTF_TELEOP_FLAT_COUNT
 * (OTF_E_CAPACITY), which write nothing. */
OTF_API int otf_teleop_tick_flat(double *out_values, size_t out_capacity, uint32_t *out_flags,
                                 otf_teleop *teleop, uint32_t faults, double time_s,
                                 const double stylus_mm[3], const double stylus_velocity_mm_s[3],
                                 double haptic_age_s, double stage_age_s, double camera_age_s);

OTF_API int otf_teleop_last_error_copy(char *buf, size_t buf_len, const otf_teleop *teleop);

#ifdef __cplusplus
}
#endif

#endif /* OTFORCE_TELEOP_H */
