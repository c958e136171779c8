/*
 * otforce/vision.h - microspheres from camera frames: detection, sub-pixel refinement,
 * classification and tracking, plus the synthetic camera the tests and the simulated rig
 * use (physics.md sections 1 and 9; paper section 4 and Fig. 3: snapshot, threshold, contours,
 * centre, radius and an ID for each sphere).
 *
 * Coordinates: the centre of the top-left pixel is (x, y) = (0, 0), as in OpenCV and
 * trackpy; x grows along a row (to the right), y down the rows. Pixel (column i, row j)
 * covers [i - 0.5, i + 0.5] x [j - 0.5, j + 0.5]. Micrometres are pixels times
 * pixel_size_um, with the same origin.
 *
 * Frames: one grayscale frame in a caller buffer, described by width and height in pixels,
 * stride_bytes (bytes from the start of one row to the next, at least width times the
 * bytes per pixel) and an otf_pixel_format. 16-bit pixels are in native byte order.
 * The library never keeps a pointer into a caller's frame.
 *
 * Image models (otf_image_model, physics.md section 9): a sphere images as a disc of radius
 * radius_px blurred by a Gaussian PSF of standard deviation psf_sigma_px over a locally
 * constant background: bright (fluorescence), dark (a bright-field absorber), a ring
 * (bright-field defocus: a dark centre in a bright ring, or the reverse), or a dome (a
 * volume-dyed fluorescent sphere, whose intensity follows the chord length through it).
 * Detection finds seeds on a smoothed, background-flattened copy, splits touching spheres
 * at the distance transform's peaks, starts each centre from radial symmetry (independent
 * of the profile) and fits the profile by least squares where the profile is known (discs
 * and domes, jointly for spheres whose images overlap); a ring's radius is its edge.
 *
 * Records: otf_sphere and otf_track are records in caller arrays. Each call that reads or
 * writes them takes the record size the caller was compiled with (pass sizeof(otf_sphere)),
 * under the same rules as option structs: older, smaller records get only the fields they
 * have; newer, larger ones get their unknown fields zeroed on output and must hold zeros
 * there on input.
 *
 * Thread safety: an otf_vision or otf_tracker handle may be used by one thread at a time
 * (calls change it); different handles are independent. otf_vision_render is pure.
 */
#ifndef OTFORCE_VISION_H
#define OTFORCE_VISION_H

#include "otforce/common.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum otf_pixel_format {
    OTF_PIXEL_GRAY8 = 8,  /* uint8_t per pixel */
    OTF_PIXEL_GRAY16 = 16 /* uint16_t per pixel, native byte order */
} otf_pixel_format;

typedef enum otf_sphere_kind {
    OTF_SPHERE_UNKNOWN = 0, /* the evidence does not decide */
    OTF_SPHERE_ANCHOR = 1,  /* fluorescent, stuck to the coverslip (physics.md section 1) */
    OTF_SPHERE_MOBILE = 2   /* non-fluorescent, free to be trapped */
} otf_sphere_kind;

typedef enum otf_threshold_policy {
    OTF_THRESHOLD_AUTO = 0, /* local background + 5 noise s.d. of the smoothed frame, the noise
                               never below its quantisation and shot-noise floor */
    OTF_THRESHOLD_FIXED = 1 /* the pixel value in otf_vision_options.threshold */
} otf_threshold_policy;

typedef enum otf_classify_channel {
    OTF_CLASSIFY_INTENSITY = 0,    /* from the brightness statistics of the detection frame */
    OTF_CLASSIFY_FLUORESCENCE = 1, /* only from a fluorescence frame (otf_vision_classify) */
    OTF_CLASSIFY_NONE = 2          /* every sphere is OTF_SPHERE_UNKNOWN */
} otf_classify_channel;

/* How a sphere images (see "Image models" above). */
typedef enum otf_image_model {
    OTF_MODEL_BRIGHT_DISC = 0, /* a uniform fluorescent sphere: a bright disc */
    OTF_MODEL_DARK_DISC = 1,   /* an absorber in bright field: a dark disc on a bright field */
    OTF_MODEL_DARK_RING = 2,   /* bright-field defocus: a dark centre inside a bright ring */
    OTF_MODEL_BRIGHT_RING = 3, /* the other side of focus: a bright centre in a dark ring */
    OTF_MODEL_DOME = 4         /* a volume-dyed fluorescent sphere: brightness follows the
                                  chord length, 2 sqrt(R^2 - rho^2), peak at the centre */
} otf_image_model;

/* Which contrast detection looks for. */
typedef enum otf_contrast {
    OTF_CONTRAST_AUTO = 0,   /* the frame decides: bright or dark spheres, rings (stated test
                                in README "Vision") */
    OTF_CONTRAST_BRIGHT = 1, /* bright discs or domes on a darker background */
    OTF_CONTRAST_DARK = 2,   /* dark discs on a brighter background */
    OTF_CONTRAST_RING = 3    /* rings of either polarity */
} otf_contrast;

/* How a disc's centre and radius are refined from its seed (rings are never fitted). */
typedef enum otf_refine {
    OTF_REFINE_PROFILE = 0, /* a least-squares fit of the image model (blurred disc or dome),
                               jointly for touching spheres: at the Cramer-Rao bound, 0.2-0.5
                               ms a sphere on crowded real frames */
    OTF_REFINE_RADIAL = 1   /* no fit: the brightness centre over pixels symmetric about it and
                               the radius of the profile's half-height edge (README "Vision");
                               3-5 times faster on crowded real frames, 1.3-1.6 x the bound
                               for a single sphere, 0.1-0.2 px for touching ones. Flagged
                               OTF_SPHERE_NO_FIT; model a disc of the frame's contrast */
} otf_refine;

/* Bits of otf_sphere.flags. */
typedef enum otf_sphere_flag {
    OTF_SPHERE_NO_SIGMA = 1,   /* no standard error could be estimated: sigma_px and
                                  sigma_radius_px are NaN */
    OTF_SPHERE_AT_EDGE = 2,    /* the image is cut by the frame's edge */
    OTF_SPHERE_NO_FIT = 4      /* the profile was not fitted (a ring, or a fit that failed):
                                  the centre is radial symmetry's, the radius the edge's */
} otf_sphere_flag;

/* Append-only; see common.h for the struct_size rules. */
typedef struct otf_vision_options {
    uint32_t struct_size;
    int32_t threshold_policy;   /* otf_threshold_policy; default OTF_THRESHOLD_AUTO */
    double pixel_size_um;       /* default 0.200 (physics.md section 2) */
    double min_radius_px;       /* smallest sphere radius to report; default 2 */
    double max_radius_px;       /* largest; default 40 (3-4 um spheres are 7.5-10 px at
                                   0.2 um/px, 20 px at 0.1 um/px) */
    double threshold;           /* pixel value for OTF_THRESHOLD_FIXED; unused otherwise */
    int32_t classify_channel;   /* otf_classify_channel; default OTF_CLASSIFY_INTENSITY */
    int32_t reserved0;          /* zero */
    double class_contrast;      /* the brightness ratio that separates anchors from mobile
                                   spheres; default 1.4 */
    int32_t contrast;           /* otf_contrast; default OTF_CONTRAST_AUTO */
    int32_t refine;             /* otf_refine; default OTF_REFINE_PROFILE (was reserved1,
                                   which had to be zero: the same layout and meaning) */
} otf_vision_options;

/* One sphere: a detection, or a sphere of a scene to render. Append-only record. */
typedef struct otf_sphere {
    uint32_t struct_size;
    int32_t id;           /* 1, 2, ... in the order of the frame's rows; renderer: ignored */
    int32_t kind;         /* otf_sphere_kind */
    int32_t neighbours;   /* spheres fitted jointly with this one (touching or close) */
    double x_px, y_px;    /* centre */
    double radius_px;     /* radius of the disc before blurring */
    double x_um, y_um;    /* centre, pixel_size_um per pixel */
    double radius_um;
    double amplitude;     /* plateau height above background, pixel values */
    double intensity;     /* background-subtracted integral: amplitude * pi * radius_px^2 */
    double background;    /* local background, pixel values */
    double psf_sigma_px;  /* fitted blur (OTF_REFINE_RADIAL: from the edge's slope; NaN for
                             rings and where the slope gives none) */
    double sigma_px;      /* standard error of each centre coordinate, from the fit (or the
                             estimator's noise propagation); NaN with OTF_SPHERE_NO_SIGMA when
                             there is none */
    double sigma_radius_px; /* standard error of radius_px; NaN likewise */
    int32_t model;        /* otf_image_model that was fitted; renderer: ignored */
    int32_t flags;        /* otf_sphere_flag bits; renderer: ignored */
    double quality;       /* 0 to 1: the share of the pixel variance in the sphere's window
                             that the model explains (R^2 of the fit; without a fit, the
                             share of the edge's open sectors that agree with its radius, of
                             a ring's rays on its circle); renderer: ignored */
} otf_sphere;

typedef struct otf_vision otf_vision;

OTF_API int otf_vision_options_init(otf_vision_options *opts, uint32_t struct_size);

/* Makes a detector; opts may be NULL for the defaults. The radius range must satisfy
 * 1 <= min_radius_px <= max_radius_px <= 200; class_contrast must exceed 1. */
OTF_API int otf_vision_new(otf_vision **out, const otf_vision_options *opts);

OTF_API void otf_vision_free(otf_vision *vision);

OTF_API int otf_vision_get_options(otf_vision_options *opts, const otf_vision *vision);

/* Detects and refines the spheres of one frame, keeps them in the handle (replacing the
 * last frame's) and writes their number. width and height must be 1 to 65536; a frame
 * with no sphere gives 0. Classifies them according to classify_channel. */
OTF_API int otf_vision_detect(size_t *out_count, otf_vision *vision, const void *pixels,
                              int32_t width, int32_t height, size_t stride_bytes,
                              int32_t pixel_format);

/* A region of interest of a frame: a camera's ROI around the trap, read at kHz rates for
 * the measured force on the trapped bead, or any rectangle of a larger frame.
 * Append-only; see common.h for the struct_size rules. */
typedef struct otf_vision_roi {
    uint32_t struct_size;
    int32_t x, y;          /* the region's top-left pixel in the frame; default 0, 0 */
    int32_t width, height; /* its size in pixels, inside the frame; 0 (default): to the
                              frame's right or bottom edge */
    int32_t single_sphere; /* 0 (default): every sphere of the region. 1: the region holds
                              one sphere (the trapped bead), which is followed from frame to
                              frame: see otf_vision_detect_roi */
    int32_t reserved0;     /* zero */
} otf_vision_roi;

OTF_API int otf_vision_roi_init(otf_vision_roi *roi, uint32_t struct_size);

/* otf_vision_detect on a region of the frame (roi NULL: the whole frame); only the region's
 * pixels are read, and the spheres are given in the frame's coordinates, with
 * OTF_SPHERE_AT_EDGE where the region's edge cuts an image. With single_sphere, at most one
 * sphere is kept (the one nearest the region's centre), and while successive calls give the
 * same region of the same size and format, each starts where the last frame's sphere was:
 * no segmentation and no radial-symmetry seed, just the profile's fit (a ring's tracing;
 * with OTF_REFINE_RADIAL, the centroid and the edge) from the last answer, with its model
 * and background. A fit that is implausible, or ends
 * further than half the radius and a pixel from its start, has lost the sphere; the region
 * is then detected afresh in the same call. Any other call (otf_vision_detect, another
 * region) ends the following. */
OTF_API int otf_vision_detect_roi(size_t *out_count, otf_vision *vision, const void *pixels,
                                  int32_t width, int32_t height, size_t stride_bytes,
                                  int32_t pixel_format, const otf_vision_roi *roi);

/* Reclassifies the spheres of the last detection from a fluorescence frame of the same
 * size: a sphere that glows above the frame's background is an anchor, one that does not
 * is mobile, and one in between is unknown. */
OTF_API int otf_vision_classify(otf_vision *vision, const void *pixels, int32_t width,
                                int32_t height, size_t stride_bytes, int32_t pixel_format);

/* Copies the last detection's spheres, sorted by id. out_capacity (in records) must be at
 * least the count otf_vision_detect returned. */
OTF_API int otf_vision_spheres(otf_sphere *out, size_t out_capacity, const otf_vision *vision,
                               uint32_t sphere_size);

OTF_API int otf_vision_last_error_copy(char *buf, size_t buf_len, const otf_vision *vision);

/* The synthetic camera. Append-only; see common.h for the struct_size rules. */
typedef struct otf_render_options {
    uint32_t struct_size;
    int32_t pixel_format;      /* otf_pixel_format; default OTF_PIXEL_GRAY16 */
    double snr;                /* signal-to-noise ratio of a mobile sphere: plateau height
                                  (or depth) over the background's noise s.d.,
                                  sqrt(background_e + read_noise_e^2); default 20 */
    double background_e;       /* background offset, photoelectrons per pixel; default 100,
                                  at most 1e9 */
    double read_noise_e;       /* Gaussian read noise s.d., electrons; default 5 */
    double gain_adu_per_e;     /* pixel values per electron; 0 (default) picks the largest
                                  gain up to 1 that keeps the brightest sphere below 80 % of
                                  full scale */
    double psf_sigma_px;       /* Gaussian PSF s.d.; default 1.0, 0.1 to 50 */
    double anchor_brightness;  /* anchor plateau over a mobile sphere's; default 2.0 */
    uint64_t seed;             /* noise seed; the same seed gives the same frame; default 1 */
    int32_t noise;             /* 1 (default): Poisson shot noise and read noise; 0: the
                                  expected frame, quantised */
    int32_t reserved0;         /* zero */
    int32_t model;             /* otf_image_model of every sphere; default
                                  OTF_MODEL_BRIGHT_DISC. A dark model's depth must not
                                  exceed the background. */
    int32_t reserved1;         /* zero */
    double ring_width_px;      /* ring models: the ring's width outside the edge; default 3 */
    double ring_ratio;         /* ring models: the ring's height over the centre's depth;
                                  default 1 */
} otf_render_options;

OTF_API int otf_render_options_init(otf_render_options *opts, uint32_t struct_size);

/* Renders count spheres (x_px, y_px, radius_px and kind of each; an unknown sphere renders
 * as a mobile one) into a frame in out_pixels, which holds out_capacity_bytes and is
 * described by width, height and stride_bytes. Each pixel integrates the blurred image
 * over its area (the pixel's box folded into the PSF as its variance, 1/12 px^2 per axis).
 * Shot noise is Poisson, drawn exactly below 30 electrons and from its normal limit above.
 * The profile is computed once per radius and placed, so the time is bounded by the pixels
 * the spheres cover: count at most 1e6, their images together at most 64 frames' area.
 * opts may be NULL for the defaults. */
OTF_API int otf_vision_render(void *out_pixels, size_t out_capacity_bytes, int32_t width,
                              int32_t height, size_t stride_bytes,
                              const otf_render_options *opts, const otf_sphere *spheres,
                              size_t count, uint32_t sphere_size);

/* Tracking: detections linked over frames into tracks with stable ids. */
typedef struct otf_tracker_options {
    uint32_t struct_size;
    int32_t max_missed_frames; /* a track survives this many frames without a detection;
                                  default 5 */
    double max_step_px;        /* largest move from the predicted position per frame;
                                  default 6 */
    double trap_capture_px;    /* a track this close to the beam is the trapped sphere;
                                  default 3 */
} otf_tracker_options;

/* One track. Append-only record. */
typedef struct otf_track {
    uint32_t struct_size;
    int32_t id;              /* stable: 1, 2, ... in order of first sight, never reused */
    int32_t kind;            /* otf_sphere_kind: the kind seen most often */
    int32_t trapped;         /* 1 for the sphere held by the beam, else 0 */
    int32_t frames_seen;     /* frames with a detection */
    int32_t frames_missed;   /* consecutive frames without one, up to now */
    int32_t detection;       /* index of this frame's detection in the update's array, or -1 */
    int32_t reserved0;
    double x_px, y_px;       /* last position (predicted while missed; the beam's if trapped) */
    double radius_px;
    double vx_px_per_frame, vy_px_per_frame;
} otf_track;

typedef struct otf_tracker otf_tracker;

OTF_API int otf_tracker_options_init(otf_tracker_options *opts, uint32_t struct_size);
OTF_API int otf_tracker_new(otf_tracker **out, const otf_tracker_options *opts);
OTF_API void otf_tracker_free(otf_tracker *tracker);

/* Adds one frame's detections and writes the number of live tracks. beam_on is 1 when the
 * trap is on at (beam_x_px, beam_y_px), else 0 (the beam position is then ignored). The
 * trapped sphere moves with the beam, not with the stage, so its track is predicted at the
 * beam (at its last place while undetected) and, like any track, survives
 * max_missed_frames frames without a detection. A track within trap_capture_px of the beam
 * becomes the trapped one; a trapped sphere seen farther than that from the beam has
 * escaped. */
OTF_API int otf_tracker_update(size_t *out_track_count, otf_tracker *tracker,
                               const otf_sphere *spheres, size_t count, uint32_t sphere_size,
                               int32_t beam_on, double beam_x_px, double beam_y_px);

/* Copies the live tracks, sorted by id. */
OTF_API int otf_tracker_tracks(otf_track *out, size_t out_capacity, const otf_tracker *tracker,
                               uint32_t track_size);

/* The id of the trapped sphere's track, or 0 when none is trapped. */
OTF_API int otf_tracker_trapped_id(int32_t *out_id, const otf_tracker *tracker);

OTF_API int otf_tracker_last_error_copy(char *buf, size_t buf_len, const otf_tracker *tracker);

#ifdef __cplusplus
}
#endif

#endif /* OTFORCE_VISION_H */
