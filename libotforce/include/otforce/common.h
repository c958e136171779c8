/*
 * otforce/common.h - conventions shared by every libotforce module.
 *
 * The C ABI is the product; these rules hold in every header and every binding.
 *
 * Naming     Everything public starts with otf_ (functions, types) or OTF_ (enum members,
 *            macros). Functions are otf_<module>_<verb>. A handle type is
 *            "typedef struct otf_x otf_x;" - the struct is typedef'd, never a pointer.
 *
 * Arguments  Output parameters come first, then the handle the call acts on, then inputs:
 *              int otf_frames_convert(double *out_xyz, size_t out_capacity,
 *                                     const otf_frames *frames, ...);
 *            Outputs are written only when the call returns OTF_OK.
 *
 * Status     Every call that can fail returns int: OTF_OK (0) or a negative otf_status.
 *            The values are pinned forever; new codes are only appended.
 *            otf_strerror() names a code with a static string.
 *
 * Messages   A failing call records a message for the calling thread (otf_last_error()).
 *            A failing call on a handle also keeps a copy in the handle
 *            (otf_<x>_last_error_copy()), because LabVIEW may run the next call on another
 *            thread. Successful calls leave both untouched, like errno.
 *
 * Handles    Opaque. Created through an out-parameter (otf_x_new(otf_x **out, ...)) and
 *            released by otf_x_free(), which accepts NULL.
 *
 * Ownership  A handle that takes another at creation keeps what it uses alive (reference
 *            counting): a guidance its scene's snapshots, a teleop its guidance and
 *            governor, a session everything it owns. Free each handle you created once,
 *            in any order; an object lives until its last user is freed. A call that
 *            hands out a handle to an object another handle owns (otf_session_scene())
 *            gives a new reference, freed like any other handle. Bindings therefore need
 *            no keep-alive code. Keeping an object alive does not share it between
 *            threads: a teleop's guidance still serves only the teleop's thread.
 *
 * Options    Option structs start with "uint32_t struct_size" and are filled by
 *            otf_<x>_options_init(&opts, sizeof opts). Fields are only ever appended:
 *            a struct from an older header (smaller struct_size) gets defaults for the
 *            fields it lacks; a struct from a newer header is accepted only if every byte
 *            this version does not know is zero, else OTF_E_STRUCT_SIZE. Passing NULL for
 *            an options pointer means "all defaults".
 *
 * Arrays     Output arrays are allocated by the caller and passed with their capacity.
 *            Points are interleaved x, y, z doubles; counts and capacities are in points.
 *            When the capacity is too small the call returns OTF_E_CAPACITY and writes
 *            nothing.
 *
 * Types      Fixed-width integers, double, size_t and const char * only: no long, no bool,
 *            no varargs, no unions, no struct by value, no callbacks. Every constant a
 *            binding needs is an enum member.
 *
 * Units      Every quantity with a unit carries it in its name: radius_um, force_pN,
 *            speed_um_s, viscosity_pa_s, drag_pN_s_per_um.
 *
 * Exceptions No C++ exception ever crosses this boundary; each entry point maps them to
 *            status codes.
 *
 * Threads    Each header states the thread safety of its module. The functions in this
 *            header are safe to call from any thread.
 */
#ifndef OTFORCE_COMMON_H
#define OTFORCE_COMMON_H

#include <stddef.h>
#include <stdint.h>

#include "otforce/version.h"

#if defined(_WIN32)
#  if defined(OTF_BUILDING)
#    define OTF_API __declspec(dllexport)
#  else
#    define OTF_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__) && defined(OTF_BUILDING)
#  define OTF_API __attribute__((visibility("default")))
#else
#  define OTF_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes. Pinned forever: append new members, never renumber. */
typedef enum otf_status {
    OTF_OK = 0,
    OTF_E_NULL = -1,          /* a required pointer argument was NULL */
    OTF_E_INVALID_ARG = -2,   /* NaN, Inf, a negative size or an unknown enum value */
    OTF_E_DOMAIN = -3,        /* finite, but outside the model's range of validity */
    OTF_E_STRUCT_SIZE = -4,   /* an option struct whose struct_size this version cannot read */
    OTF_E_CAPACITY = -5,      /* a caller-allocated array is too small */
    OTF_E_NO_MEMORY = -6,     /* an allocation failed */
    OTF_E_INTERNAL = -7,      /* a bug in libotforce; the message says where */
    OTF_E_TIMEOUT = -8,       /* a device did not answer within the call's timeout */
    OTF_E_PROTOCOL = -9,      /* a device's reply was garbled or cut short */
    OTF_E_DEVICE = -10,       /* the device reported an error (ErrorCode,<n>; GCS ERR?) */
    OTF_E_DISCONNECTED = -11, /* the device went away (EIO: unplugged or powered off) */
    OTF_E_STALLED = -12,      /* the device held the link (XOFF) past the timeout */
    OTF_E_FAULTED = -13,      /* the handle faulted earlier and refuses further commands */
    OTF_E_IO = -14,           /* a device could not be opened or configured */
    OTF_E_END_OF_STREAM = -15 /* a recorded source (files, a video) has no more frames */
} otf_status;

/* A static, human-readable name for a status code; never NULL. */
OTF_API const char *otf_strerror(int status);

/* The message of the most recent failing call on this thread, or "" if none has failed.
 * Valid until the next failing call on the same thread. */
OTF_API const char *otf_last_error(void);

/* Copies this thread's last error message into buf, snprintf-style: writes at most
 * buf_len bytes including the terminating NUL and returns the full message length.
 * buf may be NULL when buf_len is 0. */
OTF_API int otf_last_error_copy(char *buf, size_t buf_len);

/* The run-time library version; any output may be NULL. Compare it with the
 * OTF_VERSION_* macros of the header you compiled against. */
OTF_API void otf_version(int32_t *major, int32_t *minor, int32_t *patch);

/* The run-time library version as "MAJOR.MINOR.PATCH". */
OTF_API const char *otf_version_string(void);

#ifdef __cplusplus
}
#endif

#endif /* OTFORCE_COMMON_H */
