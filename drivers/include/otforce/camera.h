/*
 * otforce/camera.h - the camera: frames as grey images (physics.md sections 1 and 9).
 *
 * Frames are row-major, top row first, 8 or 16 bits in native byte order, as the caller
 * asks through otf_camera_grab_frame (otf_camera_pixel_format gives the source's own depth,
 * at which the values pass unchanged), or as 8 bits through otf_camera_grab. A 16-bit
 * source read as 8 bits is scaled by one factor for every frame: its first frame's maximum
 * to 255 for files and live cameras (a 12-bit camera divided by 256 would leave its beads
 * at 0-16 grey levels), 1/257 for sim:, whose renderer uses the whole range.
 * Colour sources are converted to grey (a source lit in one channel gives that channel;
 * others OpenCV's BGR -> grey weights).
 *
 * Backends   file:///data/run1/frame_*.png   one image or a glob of images (sorted by
 *                                    name), every page of a multi-page TIFF a frame,
 *                                    at its depth; fps=F (default 30) sets the frame times,
 *                                    loop=1 starts again after the last. Every image must
 *                                    have the first one's size.
 *            opencv:0, opencv:///dev/video0, opencv:///data/run1.avi   OpenCV
 *                                    VideoCapture: V4L2 cameras by index or device, video
 *                                    files and printf-style image sequences
 *                                    (frame_%03d.png: in a URI, frame_%2503d.png), through
 *                                    OpenCV's V4L2, FFmpeg and image-sequence backends.
 *                                    A live camera's frame time
 *                                    is the time it arrived; a recording's is its index
 *                                    over its frame rate.
 *            sim:?world=W&fps=F&exposure_s=E&roi=X,Y,W,H&snr=S&seed=N   the camera of
 *                                    the simulated world W (otforce/sim.h): frames of the
 *                                    world as the stage holds it at each exposure, rendered
 *                                    by the vision library's synthetic camera with new noise
 *                                    in every frame, in real time at F frames/s (default 30;
 *                                    at most 1000) with exposures of E s (default 0.005;
 *                                    at most 1/F). roi (default the whole sensor) is a
 *                                    region of interest in sensor pixels; snr (default 20)
 *                                    is a mobile sphere's plateau over the noise. A grab
 *                                    waits for the end of the next exposure; if the caller
 *                                    falls behind, it gets the newest finished frame and the
 *                                    skipped ones are counted as dropped.
 * Time       A grab waits at most timeout_s for its frame (a camera that stops delivering
 *            is a timeout and faults the handle, as in otforce/device.h).
 *            otf_camera_grab_frame reports the middle of each frame's exposure on
 *            CLOCK_MONOTONIC, found as otf_camera_timing says:
 *              sim:      the world's own exposure time (exact; a manual-clock world's time)
 *              opencv: live V4L2 cameras: the driver's buffer timestamp (CLOCK_MONOTONIC,
 *                        which uvcvideo takes at the start of the frame) plus half a frame
 *                        interval, the exposure assumed to fill the interval; where the
 *                        driver gives none, the arrival time minus half a frame interval
 *              file:, opencv: recordings: the recording's own spacing (index / fps)
 *                        counted from the CLOCK_MONOTONIC time of the first grab: a
 *                        replay has no exposure clock, only the intervals it was made at
 * End        A recorded source with no more frames returns OTF_E_END_OF_STREAM; that is
 *            not a fault.
 *
 * Thread safety: one handle may be used from several threads; its calls are serialised.
 */
#ifndef OTFORCE_CAMERA_H
#define OTFORCE_CAMERA_H

#include "otforce/device.h"
#include "otforce/vision.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct otf_camera otf_camera;

/* Append-only; see common.h for the struct_size rules. */
typedef struct otf_camera_options {
    uint32_t struct_size;
    double timeout_s; /* longest wait for one frame; default 2 s, at most 60 s */
} otf_camera_options;

OTF_API int otf_camera_options_init(otf_camera_options *opts, uint32_t struct_size);

/* Opens the camera named by uri; opts may be NULL. The first frame is read to learn the
 * size (a recorded source still returns it from the first grab). */
OTF_API int otf_camera_open(otf_camera **out, const char *uri, const otf_camera_options *opts);

/* Releases the handle; NULL is a no-op. */
OTF_API void otf_camera_free(otf_camera *camera);

/* The size of every frame, in pixels. */
OTF_API int otf_camera_frame_size(int32_t *out_width, int32_t *out_height,
                                  const otf_camera *camera);

/* The next frame into out_pixels (out_capacity in bytes, at least width * height), and the
 * time it was taken in seconds (out_time_s may be NULL). */
OTF_API int otf_camera_grab(uint8_t *out_pixels, size_t out_capacity, double *out_time_s,
                            otf_camera *camera);

/* How otf_camera_frame.exposure_time_s was found (see Time, above). */
typedef enum otf_camera_timing {
    OTF_CAMERA_TIMING_EXACT = 0,    /* the source's own exposure clock (sim:) */
    OTF_CAMERA_TIMING_DRIVER = 1,   /* the driver's buffer timestamp plus half an interval */
    OTF_CAMERA_TIMING_ARRIVAL = 2,  /* the arrival time minus half an interval */
    OTF_CAMERA_TIMING_RECORDED = 3  /* a recording's spacing from the first grab */
} otf_camera_timing;

/* What otf_camera_grab_frame says about a frame. Append-only; set struct_size. */
typedef struct otf_camera_frame {
    uint32_t struct_size;
    int32_t timing;           /* otf_camera_timing */
    double exposure_time_s;   /* the middle of the exposure, CLOCK_MONOTONIC s */
    double exposure_s;        /* the exposure's length where known, else 0 */
    double source_time_s;     /* the time otf_camera_grab reports for the frame */
    uint64_t index;           /* the source's frame number, from 0 */
    uint64_t dropped;         /* frames the source made that this handle skipped, since open */
    int32_t origin_x_px;      /* the frame's top-left pixel on the sensor (a region of */
    int32_t origin_y_px;      /* interest, sim:'s roi); 0 where the source has none */
} otf_camera_frame;

/* The next frame into out_pixels (out_capacity in bytes: width * height pixels of
 * pixel_format, OTF_PIXEL_GRAY8 or OTF_PIXEL_GRAY16 of otforce/vision.h; 16-bit frames of
 * an 8-bit source are scaled by 257, 8-bit frames of a 16-bit source scaled and rounded
 * as otf_camera_grab does),
 * and what is known about it (out_frame may be NULL). */
OTF_API int otf_camera_grab_frame(void *out_pixels, size_t out_capacity, int32_t pixel_format,
                                  otf_camera_frame *out_frame, otf_camera *camera);

/* Where otf_camera_grab_frame_gray8() and _gray16() put each field of otf_camera_frame. */
typedef enum otf_camera_frame_flat {
    OTF_CAMERA_FRAME_FLAT_EXPOSURE_TIME = 0, /* exposure_time_s: give it to the session */
    OTF_CAMERA_FRAME_FLAT_EXPOSURE = 1,      /* exposure_s */
    OTF_CAMERA_FRAME_FLAT_SOURCE_TIME = 2,   /* source_time_s */
    OTF_CAMERA_FRAME_FLAT_INDEX = 3,
    OTF_CAMERA_FRAME_FLAT_DROPPED = 4,
    OTF_CAMERA_FRAME_FLAT_TIMING = 5,        /* otf_camera_timing */
    OTF_CAMERA_FRAME_FLAT_ORIGIN_X = 6,      /* origin_x_px */
    OTF_CAMERA_FRAME_FLAT_ORIGIN_Y = 7,      /* origin_y_px */
    OTF_CAMERA_FRAME_FLAT_COUNT = 8          /* the array length out_capacity must reach */
} otf_camera_frame_flat;

/* otf_camera_grab_frame() at 8 or 16 bits into a contiguous frame of pixel_count pixels
 * (LabVIEW: a 2-D U8 or U16 array of height rows of width, pixel_count at least width *
 * height), and what is known about the frame as OTF_CAMERA_FRAME_FLAT_COUNT doubles
 * (counts exact below 2^53). The capacities are checked before the grab, so a refused
 * call takes no frame from the source. */
OTF_API int otf_camera_grab_frame_gray8(uint8_t *out_pixels, size_t pixel_count,
                                        double *out_values, size_t out_capacity,
                                        otf_camera *camera);
OTF_API int otf_camera_grab_frame_gray16(uint16_t *out_pixels, size_t pixel_count,
                                         double *out_values, size_t out_capacity,
                                         otf_camera *camera);

/* The source's own depth: OTF_PIXEL_GRAY8 (8) or OTF_PIXEL_GRAY16 (16), as in
 * otforce/vision.h's otf_pixel_format; otf_camera_grab_frame at this depth copies the
 * source's values unchanged. */
OTF_API int otf_camera_pixel_format(int32_t *out_format, const otf_camera *camera);

/* OTF_OK while healthy, else the status that faulted the handle. */
OTF_API int otf_camera_fault(int32_t *out_status, const otf_camera *camera);

/* Copies the message of the last failing call on this handle, snprintf-style. Returns the
 * message length, or OTF_E_NULL for a NULL handle. */
OTF_API int otf_camera_last_error_copy(char *buf, size_t buf_len, const otf_camera *camera);

#ifdef __cplusplus
}
#endif

#endif /* OTFORCE_CAMERA_H */
