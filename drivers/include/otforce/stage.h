/*
 * otforce/stage.h - the XYZ piezo stage (physics.md sections 1 and 10).
 *
 * Positions are in micrometres in the stage's own frame, interleaved x, y, z; channel or
 * axis 0/1/2 (Jena) or the URI's axes (PI, default 1,2,3) are x, y and z.
 *
 * Open       otf_stage_open reads the travel from the device (Jena dspclmin/dspclmax,
 *            PI TMN?/TMX?), switches every axis to closed loop and remote control (Jena
 *            setk + cloop, checked with stat; PI SVO, checked with SVO?) and reads the
 *            position.
 * Moves      A target outside the travel is clamped to it; the clamped axes are
 *            reported and the out-of-travel value is never sent. Only axes whose
 *            setpoint changes are sent; when all three change, the Jena backend sends
 *            one setall and the PI backend one MOV.
 * Backends   jena-nv40:PATH?baud=B   RS-232 19200 8N1 by default, CR-terminated, XON after
 *                                    every processed command (docs/protocols/jena-nv40.md).
 *                                    The driver handles XON/XOFF itself, in band.
 *            pi-gcs:PATH?baud=B&axes=1,2,3   LF-terminated GCS ASCII; ERR? after every
 *                                    command (docs/protocols/pi-gcs.md).
 *            Both take trace=FILE: every byte exchanged, with its time, is logged to FILE.
 *            replay:FILE   a trace written by trace=FILE, played back as the device.
 *            sim:?world=W&travel_um=T&slew_um_s=S&tau_s=L   the stage of the simulated
 *                                    world W (otforce/sim.h): travel [0, T] on each axis
 *                                    (T at most 10 000 um), a slew-rate limit and a
 *                                    first-order lag (defaults 80 um, 1000 um/s, 0.002 s);
 *                                    it moves the world's coverslip.
 * Stream     otf_stage_stream_start runs the moves in a thread of the handle's own:
 *            otf_stage_stream_target only stores the newest target and returns at once,
 *            so a slow link never slows the caller's loop (the 1 kHz haptic loop); the
 *            thread sends the newest target whenever the previous move has finished, and
 *            targets it never got to are superseded, not queued. After every move, and
 *            while idle, it reads the measured position whenever measure_period_s has
 *            passed since the last reading: a slow link alternates moves and reads, a fast
 *            one reads every measure_period_s (otf_stage_stream_status_get).
 * Time       Times are CLOCK_MONOTONIC seconds (a sim: stage on a manual-clock world:
 *            that world's time, otforce/sim.h). A measured position is stamped at the
 *            middle of its exchange, which lies within half the exchange of the moment
 *            the controller sampled it.
 *
 * Thread safety: one handle may be used from several threads; its calls are serialised.
 */
#ifndef OTFORCE_STAGE_H
#define OTFORCE_STAGE_H

#include "otforce/device.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct otf_stage otf_stage;

/* Append-only; see common.h for the struct_size rules. */
typedef struct otf_stage_options {
    uint32_t struct_size;
    double timeout_s; /* longest wait for one reply; default 0.5 s, at most 60 s */
    double measure_period_s; /* the stream thread's shortest interval between position
                                reads; default 0.005 s; 0: never read while streaming */
} otf_stage_options;

/* What the stream thread knows (otf_stage_stream_status). Append-only; set struct_size. */
typedef struct otf_stage_stream_status {
    uint32_t struct_size;
    int32_t measured;           /* 1 once a position has been read (also by
                                   otf_stage_position), else 0 and the fields below 0 */
    double measured_xyz_um[3];  /* the newest measured position */
    double measured_time_s;     /* when it was measured: the middle of the exchange */
    double measured_age_s;      /* now_s - measured_time_s */
    uint64_t measurements;      /* positions read since the stream last started */
    double acked_xyz_um[3];     /* the newest setpoint the device acknowledged */
    double acked_time_s;        /* when it acknowledged it (the end of the exchange); 0
                                   before the first move */
    double command_age_s;       /* how long the device has owed a command: while a target
                                   waits or is in flight, now_s minus the later of
                                   acked_time_s and the moment the stream last went from
                                   idle to busy; 0 when the device holds the newest target */
    int32_t busy;               /* 1 while a target waits or is in flight */
    int32_t reserved0;          /* zero */
    double now_s;               /* the clock reading the ages are taken at */
} otf_stage_stream_status;

OTF_API int otf_stage_options_init(otf_stage_options *opts, uint32_t struct_size);

/* Opens the stage named by uri (see above and otforce/device.h); opts may be NULL. */
OTF_API int otf_stage_open(otf_stage **out, const char *uri, const otf_stage_options *opts);

/* Stops the stream thread, closes the device and releases the handle; NULL is a no-op. */
OTF_API void otf_stage_free(otf_stage *stage);

/* The travel read at open: two points, the minimum then the maximum xyz (um).
 * out_capacity is in points and must be at least 2. */
OTF_API int otf_stage_travel(double *out_min_max_xyz_um, size_t out_capacity,
                             const otf_stage *stage);

/* Moves to target_xyz_um (one point). out_sent_xyz_um (capacity in points, may be NULL
 * with capacity 0) receives the setpoint sent after clamping; out_clamped_axes (may be
 * NULL) receives the otf_axis_bit mask of the axes that were clamped to the travel.
 * A non-finite target is refused with OTF_E_INVALID_ARG. */
OTF_API int otf_stage_move(double *out_sent_xyz_um, size_t out_capacity,
                           int32_t *out_clamped_axes, otf_stage *stage,
                           const double *target_xyz_um);

/* Reads the measured position from the device (one point). */
OTF_API int otf_stage_position(double *out_xyz_um, size_t out_capacity, otf_stage *stage);

/* The last position read or setpoint confirmed before any fault (one point): where a
 * faulted stage holds. */
OTF_API int otf_stage_last_good_position(double *out_xyz_um, size_t out_capacity,
                                         const otf_stage *stage);

/* OTF_OK while healthy, else the status that faulted the handle. */
OTF_API int otf_stage_fault(int32_t *out_status, const otf_stage *stage);

/* Starts the stream thread (see above); starting a running stream is a no-op. */
OTF_API int otf_stage_stream_start(otf_stage *stage);

/* Stores the newest target for the stream thread and returns at once. Refused while the
 * stream is stopped, for a non-finite target, and on a faulted handle. */
OTF_API int otf_stage_stream_target(otf_stage *stage, const double *target_xyz_um);

/* Counts since the stream started: targets given, moves sent, targets superseded before
 * they were sent. Any output may be NULL. */
OTF_API int otf_stage_stream_stats(uint64_t *out_targets, uint64_t *out_moves,
                                   uint64_t *out_superseded, const otf_stage *stage);

/* The newest measured position with its time, the newest acknowledged setpoint and how long
 * the device has owed a command (see otf_stage_stream_status). Takes one lock and never
 * waits for the device: callable from the 1 kHz loop, with or without the stream running. */
OTF_API int otf_stage_stream_status_get(otf_stage_stream_status *out_status,
                                        const otf_stage *stage);

/* Where otf_stage_stream_status_flat() puts each field of otf_stage_stream_status. */
typedef enum otf_stage_status_flat {
    OTF_STAGE_STATUS_FLAT_MEASURED = 0,     /* 1 once a position has been read, else 0 */
    OTF_STAGE_STATUS_FLAT_MEASURED_XYZ = 1, /* measured_xyz_um, 3 values */
    OTF_STAGE_STATUS_FLAT_MEASURED_TIME = 4,
    OTF_STAGE_STATUS_FLAT_MEASURED_AGE = 5,
    OTF_STAGE_STATUS_FLAT_MEASUREMENTS = 6,
    OTF_STAGE_STATUS_FLAT_ACKED_XYZ = 7,    /* acked_xyz_um, 3 values */
    OTF_STAGE_STATUS_FLAT_ACKED_TIME = 10,
    OTF_STAGE_STATUS_FLAT_COMMAND_AGE = 11,
    OTF_STAGE_STATUS_FLAT_BUSY = 12,
    OTF_STAGE_STATUS_FLAT_NOW = 13,
    OTF_STAGE_STATUS_FLAT_COUNT = 14        /* the array length out_capacity must reach */
} otf_stage_status_flat;

/* otf_stage_stream_status_get() into OTF_STAGE_STATUS_FLAT_COUNT doubles at the offsets
 * above (LabVIEW; counts are exact below 2^53). The same lock and the same rules. */
OTF_API int otf_stage_stream_status_flat(double *out_values, size_t out_capacity,
                                         const otf_stage *stage);

/* Stops the stream thread after the move in flight, if any; a stopped stream is a no-op. */
OTF_API int otf_stage_stream_stop(otf_stage *stage);

/* Copies the message of the last failing call on this handle, snprintf-style. Returns the
 * message length, or OTF_E_NULL for a NULL handle. */
OTF_API int otf_stage_last_error_copy(char *buf, size_t buf_len, const otf_stage *stage);

/* Copies what the device said about itself at open (identification, firmware versions,
 * status words; docs/protocols/), one "key=value" line each, snprintf-style. Returns the
 * text's length (0 for sim:), or OTF_E_NULL for a NULL handle. */
OTF_API int otf_stage_device_info_copy(char *buf, size_t buf_len, const otf_stage *stage);

#ifdef __cplusplus
}
#endif

#endif /* OTFORCE_STAGE_H */
