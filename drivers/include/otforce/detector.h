/*
 * otforce/detector.h - the position detector: a quadrant photodiode (or any analog
 * position detector) read through a data-acquisition card, in volts per channel, and the
 * bead's offset from the trap centre those volts mean (physics.md section 6); or a
 * camera's region of interest around the beam, whose frames give that offset in um.
 *
 * Samples   otf_detector_read returns the newest sample of every channel in volts (um for
 *           roi+), with its time on CLOCK_MONOTONIC, its index and what the handle
 *           skipped. It never waits for a live device:
 *             comedi:  an I/O thread of the handle converts the channels rate_hz times a
 *                      second; the read copies its newest sample (a lock-free hand-over,
 *                      a few microseconds) and checks its age
 *             sim:     computes the sample at the call's time (the world's lock and at
 *                      most its catch-up to the present: 0.5 ms steps)
 *             replay:  a table look-up
 *             roi+:    a live camera as comedi: (the I/O thread grabs and detects each
 *                      frame); a recording or a manual-clock world: grabs and detects
 *                      the next frame (a manual world moves on to its end)
 *           A channel at either end of its range (the converter's 0 or maxdata, or the
 *           simulated range) is still reported, as that end of the range in volts, and
 *           flagged in otf_detector_sample.saturated: the bead may be further out than it
 *           says.
 * Offset    otf_detector_offset_um turns volts into the bead's offset in um with the
 *           displacement sensitivity Rd of a calibration (otforce/calibration.h's
 *           displacement_sensitivity_um_per_V, per axis): x = Rd (V - V0), V0 the volts
 *           with the bead at the trap centre (physics.md section 6). The handle itself only
 *           reports volts: Rd belongs to the calibration, not to the device.
 * Backends  comedi:///dev/comedi0?subdevice=N&channels=0,1&range=R&aref=ground&rate_hz=F
 *                                   &names=x,y&lib=PATH
 *                                   an analog-input subdevice of a card driven by Linux's
 *                                   Comedi framework (docs/protocols/comedi.md). libcomedi
 *                                   (comedilib) is loaded at run time with dlopen
 *                                   (lib= names another file than libcomedi.so.0), so the
 *                                   library loads on a machine without it. subdevice
 *                                   (default: the first analog-input one), channels
 *                                   (default 0,1; at most 8, each once), range (default 0;
 *                                   a range in volts) and aref (ground, common, diff or
 *                                   other; default ground; one the subdevice cannot do is
 *                                   refused) as comedi numbers them; rate_hz (default
 *                                   2000, 1 to 20000) paces the I/O thread; names (default
 *                                   ai<N>) names the channels. A missing device, a bad
 *                                   channel list or subdevice is refused with
 *                                   OTF_E_INVALID_ARG; a conversion that fails later faults
 *                                   the handle (OTF_E_DEVICE), and so does a thread that
 *                                   brings no sample for timeout_s (OTF_E_STALLED).
 *           sim:?world=W&rd_um_per_V=R&noise_V=N&range_V=L&axes=2|3&seed=S
 *                                   the detector of the simulated world W (otforce/sim.h):
 *                                   the trapped bead's offset from the beam (sample frame)
 *                                   over Rd (default 0.5 um/V; one value or one per axis,
 *                                   "0.5,0.5"), plus white Gaussian detector noise of N V
 *                                   rms (default 0.002 V, 1 nm at the default Rd; 0 for
 *                                   none), saturated at +-L V (default 10), sampled at
 *                                   each read; channels x, y (axes=3: and z). With no bead
 *                                   trapped the detector sees only its noise.
 *           replay:FILE?pace=real|rows   a recorded trace (docs/file-formats.md, "Detector
 *                                   traces"): the header t_s,NAME_V,... and rows of
 *                                   numbers, at most 64 MiB. pace=real (default) returns
 *                                   the row recorded at the time since the first read,
 *                                   pace=rows the next row at every read. After the last
 *                                   row OTF_E_END_OF_STREAM (not a fault). Times are the
 *                                   recording's spacing from the first read's
 *                                   CLOCK_MONOTONIC time; each channel's range is the
 *                                   recording's extremes.
 *           roi+CAMERA&min_rate_hz=R&region_px=N   a camera's region of interest around
 *                                   the beam, read at a high frame rate: CAMERA is any
 *                                   camera URI of otforce/camera.h (roi+sim:?world=W&
 *                                   fps=1000&roi=218,218,64,64 is the default simulated
 *                                   world's camera reading 64 x 64 px around its beam at
 *                                   1 kHz); min_rate_hz and region_px are the detector's
 *                                   and the rest goes to the camera. Each frame's one bead
 *                                   is found by otf_vision_detect_roi with single_sphere
 *                                   (otforce/vision.h) in region_px x region_px (default
 *                                   64, 16 to 4096) around the beam inside the frame
 *                                   (afresh, with its neighbours, after a frame in which it
 *                                   touched another sphere), and its centre turned
 *                                   into the offset from the beam in um, channels x and y
 *                                   (otf_detector_unit: OTF_DETECTOR_UNIT_UM; no Rd):
 *                                   offset = (centre_px + the frame's origin on the sensor)
 *                                   * pixel_size_um - beam_camera_um, with the geometry of
 *                                   otf_detector_options (a sim: camera without it: its
 *                                   world's). Samples are frames: time_s is the middle of
 *                                   the frame's exposure, index its frame number. A frame
 *                                   whose bead is not found, is cut by the frame's edge, or
 *                                   lies further than its radius from the beam (the focus
 *                                   lies inside a held bead) gives no offset: it is counted
 *                                   in otf_detector_sample.undetected, and reads go on
 *                                   returning the newest frame that showed the bead, with
 *                                   its own (older) time and index: never a made-up
 *                                   offset. A live camera (a real-clock sim: world, V4L2)
 *                                   is read by an I/O thread of the handle, paced by the
 *                                   camera; a recording or a manual-clock world by each
 *                                   read (the next frame). The open reads frames until one
 *                                   shows the bead (at most timeout_s of the camera's time,
 *                                   or 1000 frames) and then, from a live camera, for 0.1 s
 *                                   (else two frames): a beam outside
 *                                   the frame, no bead, or a camera that gives fewer than
 *                                   min_rate_hz frames a second (default 500, 1 to 20000;
 *                                   frames it drops because the detection falls behind
 *                                   count against it) are refused with OTF_E_INVALID_ARG
 *                                   and a message that says which.
 * Faults    otforce/device.h.
 *
 * Thread safety: one handle may be used from several threads; its calls are serialised.
 */
#ifndef OTFORCE_DETECTOR_H
#define OTFORCE_DETECTOR_H

#include "otforce/device.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct otf_detector otf_detector;

/* The most channels one handle reads. */
typedef enum otf_detector_limit { OTF_DETECTOR_MAX_CHANNELS = 8 } otf_detector_limit;

/* Append-only; see common.h for the struct_size rules. */
typedef struct otf_detector_options {
    uint32_t struct_size;
    double timeout_s; /* longest wait for the device, and the oldest sample a read accepts
                         from the I/O thread; default 0.5 s, at most 60 s */
    /* The rig's geometry for a camera source (roi+), as in otforce/session.h's
     * otf_session_options (pass the session's own): NaN (default) takes a sim: camera's
     * world's and is refused for any other camera. Appended in 0.x. */
    double beam_camera_um[3]; /* the beam's focus in the camera frame (x, y used) */
    double pixel_size_um;     /* one camera pixel in the sample */
} otf_detector_options;

/* What a detector's values are (otf_detector_unit). */
typedef enum otf_detector_value_unit {
    OTF_DETECTOR_UNIT_VOLTS = 0, /* volts: the offset needs Rd (otf_detector_offset_um) */
    OTF_DETECTOR_UNIT_UM = 1     /* the bead's offset from the beam in um (roi+) */
} otf_detector_value_unit;

/* What otf_detector_read says about a sample. Append-only; set struct_size. */
typedef struct otf_detector_sample {
    uint32_t struct_size;
    int32_t channel_count;  /* values written to out_volts */
    double time_s;          /* CLOCK_MONOTONIC s: the middle of the sample's conversions */
    uint64_t index;         /* the source's sample number, from 0 */
    uint64_t skipped;       /* samples the source made that this handle's reads skipped,
                               since open */
    uint32_t saturated;     /* bit c: channel c at an end of its range */
    int32_t reserved0;      /* zero */
    /* A camera source (roi+), appended in 0.x; zero for the others: */
    uint64_t undetected;    /* frames without the bead (see roi+), since open */
    uint64_t dropped;       /* frames the camera made that the detector never got (it fell
                               behind), since open */
    double detect_s;        /* the detection of this sample's frame, seconds */
    double latency_s;       /* a live camera: from the middle of this sample's exposure to
                               its offset being ready (the rest of the exposure, the
                               transfer or rendering, the detection); 0 for a recording or
                               a manual-clock world */
} otf_detector_sample;

OTF_API int otf_detector_options_init(otf_detector_options *opts, uint32_t struct_size);

/* Opens the detector named by uri; opts may be NULL. */
OTF_API int otf_detector_open(otf_detector **out, const char *uri,
                              const otf_detector_options *opts);

/* Stops the I/O thread, closes the device and releases the handle; NULL is a no-op. It
 * waits for a conversion in progress (comedi drivers bound their own conversions) and at
 * most one period of the I/O thread. */
OTF_API void otf_detector_free(otf_detector *detector);

/* What the values of otf_detector_read are: OTF_DETECTOR_UNIT_VOLTS or
 * OTF_DETECTOR_UNIT_UM. */
OTF_API int otf_detector_unit(int32_t *out_unit, const otf_detector *detector);

/* How many channels every sample has. */
OTF_API int otf_detector_channel_count(int32_t *out_count, const otf_detector *detector);

/* Copies channel's name ("x", "ai0", a replay column's name without _V), snprintf-style;
 * returns its length. */
OTF_API int otf_detector_channel_name_copy(char *buf, size_t buf_len,
                                           const otf_detector *detector, int32_t channel);

/* The channel's range in volts: the converter's (comedi:), the simulated one (sim:) or
 * the recording's extremes (replay:); in um for roi+: the offsets the frame can show. */
OTF_API int otf_detector_channel_range(double *out_min_V, double *out_max_V,
                                       const otf_detector *detector, int32_t channel);

/* The newest sample: one value per channel into out_volts (out_capacity values at least
 * the channel count; um for a roi+ source), and what is known about it (out_sample may be
 * NULL). */
OTF_API int otf_detector_read(double *out_volts, size_t out_capacity,
                              otf_detector_sample *out_sample, otf_detector *detector);

/* Where otf_detector_read_flat() puts each field of otf_detector_sample. */
typedef enum otf_detector_sample_flat {
    OTF_DETECTOR_SAMPLE_FLAT_CHANNEL_COUNT = 0, /* values written to out_volts */
    OTF_DETECTOR_SAMPLE_FLAT_TIME = 1,          /* time_s, CLOCK_MONOTONIC */
    OTF_DETECTOR_SAMPLE_FLAT_INDEX = 2,
    OTF_DETECTOR_SAMPLE_FLAT_SKIPPED = 3,
    OTF_DETECTOR_SAMPLE_FLAT_SATURATED = 4,     /* the saturated bits, as a whole number */
    OTF_DETECTOR_SAMPLE_FLAT_UNDETECTED = 5,
    OTF_DETECTOR_SAMPLE_FLAT_DROPPED = 6,
    OTF_DETECTOR_SAMPLE_FLAT_DETECT_S = 7,
    OTF_DETECTOR_SAMPLE_FLAT_LATENCY_S = 8,
    OTF_DETECTOR_SAMPLE_FLAT_COUNT = 9          /* the array length out_capacity must reach */
} otf_detector_sample_flat;

/* otf_detector_read() with what is known about the sample as OTF_DETECTOR_SAMPLE_FLAT_COUNT
 * doubles (LabVIEW; counts exact below 2^53). Both capacities are checked before the read,
 * so a refused call takes no sample (a replay: row) from the source. */
OTF_API int otf_detector_read_flat(double *out_volts, size_t volts_capacity, double *out_values,
                                   size_t out_capacity, otf_detector *detector);

/* The bead's offset in um for count channels: out_offset_um[i] = rd_um_per_V[i] *
 * (volts[i] - zero_V[i]); zero_V may be NULL (all zero). Every value must be finite and
 * every Rd non-zero (its sign is the detector axis's direction in the sample frame). */
OTF_API int otf_detector_offset_um(double *out_offset_um, size_t out_capacity,
                                   const double *volts, const double *zero_V,
                                   const double *rd_um_per_V, size_t count);

/* OTF_OK while healthy, else the status that faulted the handle. */
OTF_API int otf_detector_fault(int32_t *out_status, const otf_detector *detector);

/* Copies the message of the last failing call on this handle, snprintf-style. Returns the
 * message length, or OTF_E_NULL for a NULL handle. */
OTF_API int otf_detector_last_error_copy(char *buf, size_t buf_len,
                                         const otf_detector *detector);

/* Copies what the device said about itself at open (comedi: the driver, board, subdevice,
 * maxdata and range of each channel), one "key=value" line each, snprintf-style. Returns
 * the text's length, or OTF_E_NULL for a NULL handle. */
OTF_API int otf_detector_device_info_copy(char *buf, size_t buf_len,
                                          const otf_detector *detector);

#ifdef __cplusplus
}
#endif

#endif /* OTFORCE_DETECTOR_H */
