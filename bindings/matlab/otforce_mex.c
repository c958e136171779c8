/*
 * otforce_mex.c - the one MEX gateway of the MATLAB/Octave bindings (package +otforce).
 *
 *   out = otforce_mex('command', args...)
 *
 * The first argument names a command (the C function without its otf_ prefix); a table
 * maps it to a handler that checks the count, class and size of every argument before it
 * calls libotforce. Handles never leave as pointers: the gateway keeps them in a table and
 * gives MATLAB an id (a double) that encodes slot and generation, so a stale, freed or
 * wrong-kind id is an error, never a crash or a double free. mexAtExit frees whatever is
 * left when the MEX file is cleared.
 *
 * Errors are raised with the identifier otforce:<STATUS> (e.g. otforce:E_DOMAIN) and the
 * library's message - from the handle's own copy for calls on a handle.
 *
 * It links libotforce and libotforce_drivers (the position detector of otforce/detector.h).
 *
 * Builds with MATLAB's mex and with Octave's mkoctfile --mex (bindings/matlab/CMakeLists.txt).
 * Adding a module: write its handlers, add rows to `commands`, and for a new handle type a
 * kind with its free and last_error_copy functions in `kinds`.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "mex.h"
#include "otforce/detector.h"
#include "otforce/otforce.h"

/* --- errors ------------------------------------------------------------------------- */

static const char *status_id(int status) {
    switch (status) {
        case OTF_E_NULL: return "otforce:E_NULL";
        case OTF_E_INVALID_ARG: return "otforce:E_INVALID_ARG";
        case OTF_E_DOMAIN: return "otforce:E_DOMAIN";
        case OTF_E_STRUCT_SIZE: return "otforce:E_STRUCT_SIZE";
        case OTF_E_CAPACITY: return "otforce:E_CAPACITY";
        case OTF_E_NO_MEMORY: return "otforce:E_NO_MEMORY";
        case OTF_E_INTERNAL: return "otforce:E_INTERNAL";
        case OTF_E_TIMEOUT: return "otforce:E_TIMEOUT";
        case OTF_E_PROTOCOL: return "otforce:E_PROTOCOL";
        case OTF_E_DEVICE: return "otforce:E_DEVICE";
        case OTF_E_DISCONNECTED: return "otforce:E_DISCONNECTED";
        case OTF_E_STALLED: return "otforce:E_STALLED";
        case OTF_E_FAULTED: return "otforce:E_FAULTED";
        case OTF_E_IO: return "otforce:E_IO";
        case OTF_E_END_OF_STREAM: return "otforce:E_END_OF_STREAM";
    }
    return "otforce:E_UNKNOWN";
}

static void fail_arg(const char *command, const char *what) {
    mexErrMsgIdAndTxt("otforce:bad_argument", "otforce_mex('%s'): %s", command, what);
}

/* --- handles ------------------------------------------------------------------------ */

typedef enum { KIND_FRAMES, KIND_SCENE, KIND_GUIDANCE, KIND_GOVERNOR, KIND_TRAP, KIND_TELEOP, KIND_SESSION, KIND_DETECTOR, KIND_COUNT } kind_t;

typedef struct {
    const char *name;
    void (*free_fn)(void *);
    int (*error_copy)(char *, size_t, const void *);
} kind_info;

static void free_frames(void *p) { otf_frames_free((otf_frames *)p); }
static void free_scene(void *p) { otf_scene_free((otf_scene *)p); }
static void free_guidance(void *p) { otf_guidance_free((otf_guidance *)p); }
static void free_governor(void *p) { otf_governor_free((otf_governor *)p); }
static void free_trap(void *p) { otf_trap_free((otf_trap *)p); }
static void free_teleop(void *p) { otf_teleop_free((otf_teleop *)p); }
static void free_session(void *p) { otf_session_free((otf_session *)p); }
static void free_detector(void *p) { otf_detector_free((otf_detector *)p); }
static int copy_frames(char *b, size_t n, const void *p) { return otf_frames_last_error_copy(b, n, (const otf_frames *)p); }
static int copy_scene(char *b, size_t n, const void *p) { return otf_scene_last_error_copy(b, n, (const otf_scene *)p); }
static int copy_guidance(char *b, size_t n, const void *p) { return otf_guidance_last_error_copy(b, n, (const otf_guidance *)p); }
static int copy_governor(char *b, size_t n, const void *p) { return otf_governor_last_error_copy(b, n, (const otf_governor *)p); }
static int copy_trap(char *b, size_t n, const void *p) { return otf_trap_last_error_copy(b, n, (const otf_trap *)p); }
static int copy_teleop(char *b, size_t n, const void *p) { return otf_teleop_last_error_copy(b, n, (const otf_teleop *)p); }
static int copy_session(char *b, size_t n, const void *p) { return otf_session_last_error_copy(b, n, (const otf_session *)p); }
static int copy_detector(char *b, size_t n, const void *p) { return otf_detector_last_error_copy(b, n, (const otf_detector *)p); }

static const kind_info kinds[KIND_COUNT] = {
    {"frames", free_frames, copy_frames},
    {"scene", free_scene, copy_scene},
    {"guidance", free_guidance, copy_guidance},
    {"governor", free_governor, copy_governor},
    {"trap", free_trap, copy_trap},
    {"teleop", free_teleop, copy_teleop},
    {"session", free_session, copy_session},
    {"detector", free_detector, copy_detector},
};

enum { SLOTS = 4096 };
typedef struct {
    void *ptr;          /* NULL when free */
    kind_t kind;
    uint64_t generation;
} slot_t;
static slot_t slots[SLOTS];
static int at_exit_registered;

static void free_all(void) {
    int i;
    for (i = 0; i < SLOTS; ++i)
        if (slots[i].ptr != NULL) {
            kinds[slots[i].kind].free_fn(slots[i].ptr);
            slots[i].ptr = NULL;
        }
}

/* id = generation * SLOTS + slot + 1, exact in a double (below 2^53). Generations start
 * from a 21-bit base drawn from the clock and the address the MEX file was loaded at, so
 * an id kept from before a "clear otforce_mex" practically never names a handle made
 * after it (a chance of about 1 in 2 million per reload). */
static void start_generations(void) {
    const uint64_t mix = (uint64_t)time(NULL) ^ ((uint64_t)(uintptr_t)slots >> 12) * 2654435761u;
    const uint64_t base = (mix & 0x1FFFFF) << 20;
    int i;
    for (i = 0; i < SLOTS; ++i) slots[i].generation = base;
}

static mxArray *new_handle(kind_t kind, void *ptr) {
    int i;
    for (i = 0; i < SLOTS && slots[i].ptr != NULL; ++i) {}
    if (i == SLOTS) {
        kinds[kind].free_fn(ptr);
        mexErrMsgIdAndTxt("otforce:too_many_handles",
                          "otforce: %d handles are open; free some first", SLOTS);
    }
    slots[i].ptr = ptr;
    slots[i].kind = kind;
    slots[i].generation += 1;
    return mxCreateDoubleScalar((double)slots[i].generation * SLOTS + i + 1);
}

static slot_t *find_slot(const char *command, const mxArray *a, kind_t kind, const char *name) {
    char what[160];
    double id;
    if (!mxIsDouble(a) || mxIsComplex(a) || mxGetNumberOfElements(a) != 1) {
        snprintf(what, sizeof what, "%s must be an otforce %s handle (a scalar id)", name,
                 kinds[kind].name);
        fail_arg(command, what);
    }
    id = mxGetScalar(a);
    if (id >= 1 && id <= 9007199254740992.0 && id == floor(id)) {
        const uint64_t k = (uint64_t)id - 1;
        slot_t *s = &slots[k % SLOTS];
        if (s->ptr != NULL && s->generation == k / SLOTS) {
            if (s->kind == kind) return s;
            snprintf(what, sizeof what, "%s is a %s handle; a %s handle is needed", name,
                     kinds[s->kind].name, kinds[kind].name);
            fail_arg(command, what);
        }
    }
    snprintf(what, sizeof what, "%s is not an open otforce handle (freed already?)", name);
    fail_arg(command, what);
    return NULL;
}

/* Raises the status of a failed call: the handle's message when there is a handle. */
static void check(int status, const char *function, const slot_t *handle) {
    char message[1024];
    if (status == OTF_OK) return;
    if (handle != NULL)
        kinds[handle->kind].error_copy(message, sizeof message, handle->ptr);
    else
        otf_last_error_copy(message, sizeof message);
    if (message[0] == '\0') snprintf(message, sizeof message, "%s: %s", function, otf_strerror(status));
    mexErrMsgIdAndTxt(status_id(status), "%s [%s, %d]", message, status_id(status) + 8, status);
}

/* --- arguments ---------------------------------------------------------------------- */

typedef struct {
    const char *command;
    int nrhs;
    const mxArray **prhs;
} args_t;

static const mxArray *arg(const args_t *a, int i) { return a->prhs[i]; }

static int is_real_double(const mxArray *m) {
    return mxIsDouble(m) && !mxIsComplex(m) && !mxIsSparse(m);
}

static double arg_double(const args_t *a, int i, const char *name) {
    char what[160];
    if (!is_real_double(arg(a, i)) || mxGetNumberOfElements(arg(a, i)) != 1) {
        snprintf(what, sizeof what, "%s must be a real double scalar", name);
        fail_arg(a->command, what);
    }
    return mxGetScalar(arg(a, i));
}

/* An integer held in a double (MATLAB's default numbers), in [lo, hi]. */
static double arg_integer(const args_t *a, int i, const char *name, double lo, double hi) {
    char what[200];
    const double v = arg_double(a, i, name);
    if (!(v == floor(v) && v >= lo && v <= hi)) {
        snprintf(what, sizeof what, "%s is %g; it must be a whole number from %.0f to %.0f",
                 name, v, lo, hi);
        fail_arg(a->command, what);
    }
    return v;
}

static void arg_vec3(const args_t *a, int i, const char *name, double out[3]) {
    char what[160];
    const mxArray *m = arg(a, i);
    if (!is_real_double(m) || mxGetNumberOfElements(m) != 3 || mxGetNumberOfDimensions(m) != 2 ||
        (mxGetM(m) != 1 && mxGetN(m) != 1)) {
        snprintf(what, sizeof what, "%s must be a real double 3-vector", name);
        fail_arg(a->command, what);
    }
    memcpy(out, mxGetPr(m), 3 * sizeof(double));
}

/* An N-by-3 matrix as interleaved xyz (mxMalloc'd: freed even if an error follows). */
static double *arg_points(const args_t *a, int i, const char *name, size_t *count) {
    char what[160];
    const mxArray *m = arg(a, i);
    size_t n, k;
    double *xyz;
    const double *pr;
    if (!is_real_double(m) || mxGetNumberOfDimensions(m) != 2 ||
        (mxGetN(m) != 3 && mxGetNumberOfElements(m) != 0)) {
        snprintf(what, sizeof what, "%s must be a real double N-by-3 matrix", name);
        fail_arg(a->command, what);
    }
    n = mxGetM(m);
    xyz = (double *)mxMalloc(3 * n * sizeof(double) + 1);
    pr = mxGetPr(m);
    for (k = 0; k < n; ++k) {
        xyz[3 * k] = pr[k];
        xyz[3 * k + 1] = pr[n + k];
        xyz[3 * k + 2] = pr[2 * n + k];
    }
    *count = n;
    return xyz;
}

static mxArray *points_out(const double *xyz, size_t n) {
    mxArray *m = mxCreateDoubleMatrix(n, 3, mxREAL);
    double *pr = mxGetPr(m);
    size_t k;
    for (k = 0; k < n; ++k) {
        pr[k] = xyz[3 * k];
        pr[n + k] = xyz[3 * k + 1];
        pr[2 * n + k] = xyz[3 * k + 2];
    }
    return m;
}

static mxArray *row3(const double v[3]) {
    mxArray *m = mxCreateDoubleMatrix(1, 3, mxREAL);
    memcpy(mxGetPr(m), v, 3 * sizeof(double));
    return m;
}

/* --- option structs: MATLAB struct fields <-> C struct fields, by a table ------------ */

typedef enum { F_DOUBLE, F_INT32, F_UINT32, F_DOUBLE3, F_SIZE, F_UINT64 } field_type;
typedef struct {
    const char *name;
    size_t offset;
    field_type type;
} field_t;

#define FIELD(S, f, t) {#f, offsetof(S, f), t}
static const field_t frames_fields[] = {
    FIELD(otf_frames_options, pixel_size_um, F_DOUBLE),
    FIELD(otf_frames_options, image_px_per_haptic_mm, F_DOUBLE),
    FIELD(otf_frames_options, display_N_per_pN, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t scene_fields[] = {
    FIELD(otf_scene_options, spatial_index, F_INT32), {NULL, 0, F_DOUBLE}};
static const field_t guidance_fields[] = {
    FIELD(otf_guidance_options, goal_kernel, F_INT32),
    FIELD(otf_guidance_options, obstacle_kernel, F_INT32),
    FIELD(otf_guidance_options, alpha_N_per_mm, F_DOUBLE),
    FIELD(otf_guidance_options, beta_mm2_per_N, F_DOUBLE),
    FIELD(otf_guidance_options, influence_factor, F_DOUBLE),
    FIELD(otf_guidance_options, firas_eta_N_mm3, F_DOUBLE),
    FIELD(otf_guidance_options, fixture_stiffness_N_per_mm, F_DOUBLE),
    FIELD(otf_guidance_options, fixture_activation_factor, F_DOUBLE),
    FIELD(otf_guidance_options, damping_N_s_per_mm, F_DOUBLE),
    FIELD(otf_guidance_options, device_max_damping_N_s_per_mm, F_DOUBLE),
    FIELD(otf_guidance_options, force_max_N, F_DOUBLE),
    FIELD(otf_guidance_options, ramp_in_s, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t governor_fields[] = {
    FIELD(otf_governor_options, max_speed_um_s, F_DOUBLE),
    FIELD(otf_governor_options, travel_min_um, F_DOUBLE3),
    FIELD(otf_governor_options, travel_max_um, F_DOUBLE3),
    FIELD(otf_governor_options, max_dt_s, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t plan_fields[] = {
    FIELD(otf_plan_options, fallback, F_INT32),
    FIELD(otf_plan_options, max_step_um, F_DOUBLE),
    FIELD(otf_plan_options, min_step_um, F_DOUBLE),
    FIELD(otf_plan_options, goal_tolerance_um, F_DOUBLE),
    FIELD(otf_plan_options, vertex_spacing_um, F_DOUBLE),
    FIELD(otf_plan_options, max_iterations, F_UINT32),
    FIELD(otf_plan_options, astar_cell_um, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t trap_fields[] = {
    FIELD(otf_trap_options, radius_um, F_DOUBLE),
    FIELD(otf_trap_options, temperature_c, F_DOUBLE),
    FIELD(otf_trap_options, height_um, F_DOUBLE),
    FIELD(otf_trap_options, stiffness_x_pN_per_um, F_DOUBLE),
    FIELD(otf_trap_options, stiffness_y_pN_per_um, F_DOUBLE),
    FIELD(otf_trap_options, stiffness_z_pN_per_um, F_DOUBLE),
    FIELD(otf_trap_options, escape_force_pN, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t learning_fields[] = {
    FIELD(otf_learning_fit, converged, F_INT32),
    FIELD(otf_learning_fit, steady_state_trial, F_INT32),
    FIELD(otf_learning_fit, a, F_DOUBLE),
    FIELD(otf_learning_fit, b, F_DOUBLE),
    FIELD(otf_learning_fit, c, F_DOUBLE),
    FIELD(otf_learning_fit, a_err, F_DOUBLE),
    FIELD(otf_learning_fit, b_err, F_DOUBLE),
    FIELD(otf_learning_fit, c_err, F_DOUBLE),
    FIELD(otf_learning_fit, r2, F_DOUBLE),
    FIELD(otf_learning_fit, rms_residual, F_DOUBLE),
    FIELD(otf_learning_fit, steady_state_x, F_DOUBLE),
    FIELD(otf_learning_fit, relative_tolerance, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t escape_fields[] = {
    FIELD(otf_escape_options, radius_um, F_DOUBLE),
    FIELD(otf_escape_options, temperature_c, F_DOUBLE),
    FIELD(otf_escape_options, working_height_um, F_DOUBLE),
    FIELD(otf_escape_options, ramp_height_um, F_DOUBLE),
    FIELD(otf_escape_options, threshold_um, F_DOUBLE),
    FIELD(otf_escape_options, linear_fraction, F_DOUBLE),
    FIELD(otf_escape_options, distribution, F_INT32),
    FIELD(otf_escape_options, confidence, F_DOUBLE),
    FIELD(otf_escape_options, safety_margin, F_DOUBLE),
    FIELD(otf_escape_options, governor_escape_probability, F_DOUBLE),
    FIELD(otf_escape_options, display_force_cap_N, F_DOUBLE),
    FIELD(otf_escape_options, stylus_mm_per_sample_um, F_DOUBLE),
    FIELD(otf_escape_options, max_stable_damping_Ns_per_mm, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t escape_result_fields[] = {
    FIELD(otf_escape_result, converged, F_INT32),
    FIELD(otf_escape_result, ramp_count, F_INT32),
    FIELD(otf_escape_result, escaped_count, F_INT32),
    FIELD(otf_escape_result, drag_point_count, F_INT32),
    FIELD(otf_escape_result, escape_velocity_um_s, F_DOUBLE),
    FIELD(otf_escape_result, escape_velocity_err_um_s, F_DOUBLE),
    FIELD(otf_escape_result, escape_velocity_low_um_s, F_DOUBLE),
    FIELD(otf_escape_result, escape_velocity_high_um_s, F_DOUBLE),
    FIELD(otf_escape_result, escape_velocity_spread_um_s, F_DOUBLE),
    FIELD(otf_escape_result, escape_velocity_spread_err_um_s, F_DOUBLE),
    FIELD(otf_escape_result, escape_velocity_spread_low_um_s, F_DOUBLE),
    FIELD(otf_escape_result, escape_velocity_spread_high_um_s, F_DOUBLE),
    FIELD(otf_escape_result, drag_pN_s_per_um, F_DOUBLE),
    FIELD(otf_escape_result, escape_force_pN, F_DOUBLE),
    FIELD(otf_escape_result, escape_force_err_pN, F_DOUBLE),
    FIELD(otf_escape_result, stiffness_pN_per_um, F_DOUBLE),
    FIELD(otf_escape_result, stiffness_err_pN_per_um, F_DOUBLE),
    FIELD(otf_escape_result, bulk_escape_velocity_um_s, F_DOUBLE),
    FIELD(otf_escape_result, faxen_factor, F_DOUBLE),
    FIELD(otf_escape_result, max_velocity_um_s, F_DOUBLE),
    FIELD(otf_escape_result, governor_velocity_um_s, F_DOUBLE),
    FIELD(otf_escape_result, haptic_damping_Ns_per_mm, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t height_fields[] = {
    FIELD(otf_height_fit, converged, F_INT32),
    FIELD(otf_height_fit, bulk_escape_velocity_um_s, F_DOUBLE),
    FIELD(otf_height_fit, bulk_escape_velocity_err_um_s, F_DOUBLE),
    FIELD(otf_height_fit, height_offset_um, F_DOUBLE),
    FIELD(otf_height_fit, height_offset_err_um, F_DOUBLE),
    FIELD(otf_height_fit, rms_residual_um_s, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t psd_fields[] = {
    FIELD(otf_psd_options, radius_um, F_DOUBLE),
    FIELD(otf_psd_options, temperature_c, F_DOUBLE),
    FIELD(otf_psd_options, height_um, F_DOUBLE),
    FIELD(otf_psd_options, camera_exposure_s, F_DOUBLE),
    FIELD(otf_psd_options, fit_min_hz, F_DOUBLE),
    FIELD(otf_psd_options, fit_max_hz, F_DOUBLE),
    FIELD(otf_psd_options, block_length, F_SIZE),
    FIELD(otf_psd_options, hydrodynamic, F_INT32),
    FIELD(otf_psd_options, bead_density_kg_m3, F_DOUBLE),
    FIELD(otf_psd_options, fluid_density_kg_m3, F_DOUBLE),
    FIELD(otf_psd_options, detector, F_INT32),
    FIELD(otf_psd_options, diode_frequency_hz, F_DOUBLE),
    FIELD(otf_psd_options, diode_alpha, F_DOUBLE),
    FIELD(otf_psd_options, diode_alpha_fixed, F_INT32),
    FIELD(otf_psd_options, units, F_INT32),
    FIELD(otf_psd_options, viscosity_pa_s, F_DOUBLE),
    FIELD(otf_psd_options, noise_floor, F_INT32), {NULL, 0, F_DOUBLE}};
static const field_t psd_result_fields[] = {
    FIELD(otf_psd_result, converged, F_INT32),
    FIELD(otf_psd_result, block_count, F_INT32),
    FIELD(otf_psd_result, fit_point_count, F_INT32),
    FIELD(otf_psd_result, block_length, F_INT32),
    FIELD(otf_psd_result, corner_frequency_hz, F_DOUBLE),
    FIELD(otf_psd_result, corner_frequency_err_hz, F_DOUBLE),
    FIELD(otf_psd_result, diffusion_um2_per_s, F_DOUBLE),
    FIELD(otf_psd_result, diffusion_err_um2_per_s, F_DOUBLE),
    FIELD(otf_psd_result, diffusion_expected_um2_per_s, F_DOUBLE),
    FIELD(otf_psd_result, drag_pN_s_per_um, F_DOUBLE),
    FIELD(otf_psd_result, stiffness_pN_per_um, F_DOUBLE),
    FIELD(otf_psd_result, stiffness_err_pN_per_um, F_DOUBLE),
    FIELD(otf_psd_result, equipartition_stiffness_pN_per_um, F_DOUBLE),
    FIELD(otf_psd_result, equipartition_stiffness_err_pN_per_um, F_DOUBLE),
    FIELD(otf_psd_result, is_calibration, F_INT32),
    FIELD(otf_psd_result, quality, F_INT32),
    FIELD(otf_psd_result, detector, F_INT32),
    FIELD(otf_psd_result, units, F_INT32),
    FIELD(otf_psd_result, chi2_per_dof, F_DOUBLE),
    FIELD(otf_psd_result, backing_percent, F_DOUBLE),
    FIELD(otf_psd_result, fit_min_hz, F_DOUBLE),
    FIELD(otf_psd_result, fit_max_hz, F_DOUBLE),
    FIELD(otf_psd_result, diode_frequency_hz, F_DOUBLE),
    FIELD(otf_psd_result, diode_frequency_err_hz, F_DOUBLE),
    FIELD(otf_psd_result, diode_alpha, F_DOUBLE),
    FIELD(otf_psd_result, diode_alpha_err, F_DOUBLE),
    FIELD(otf_psd_result, viscosity_pa_s, F_DOUBLE),
    FIELD(otf_psd_result, diffusion_V2_per_s, F_DOUBLE),
    FIELD(otf_psd_result, diffusion_err_V2_per_s, F_DOUBLE),
    FIELD(otf_psd_result, displacement_sensitivity_um_per_V, F_DOUBLE),
    FIELD(otf_psd_result, displacement_sensitivity_err_um_per_V, F_DOUBLE),
    FIELD(otf_psd_result, force_sensitivity_pN_per_V, F_DOUBLE),
    FIELD(otf_psd_result, force_sensitivity_err_pN_per_V, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t metrics_fields[] = {
    FIELD(otf_trial_metrics, bound, F_INT32),
    FIELD(otf_trial_metrics, completion_time_s, F_DOUBLE),
    FIELD(otf_trial_metrics, steering_contact_s, F_DOUBLE),
    FIELD(otf_trial_metrics, steering_max_penetration_um, F_DOUBLE),
    FIELD(otf_trial_metrics, binding_contact_s, F_DOUBLE),
    FIELD(otf_trial_metrics, binding_max_penetration_um, F_DOUBLE),
    FIELD(otf_trial_metrics, binding_max_angle_deg, F_DOUBLE),
    FIELD(otf_trial_metrics, final_angle_deg, F_DOUBLE),
    FIELD(otf_trial_metrics, final_elevation_um, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t teleop_fields[] = {
    FIELD(otf_teleop_options, beam_camera_um, F_DOUBLE3),
    FIELD(otf_teleop_options, haptic_stale_s, F_DOUBLE),
    FIELD(otf_teleop_options, stage_stale_s, F_DOUBLE),
    FIELD(otf_teleop_options, camera_stale_s, F_DOUBLE),
    FIELD(otf_teleop_options, max_force_step_N, F_DOUBLE),
    FIELD(otf_teleop_options, max_tick_gap_s, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t session_fields[] = {
    FIELD(otf_session_options, engage_buttons, F_INT32),
    FIELD(otf_session_options, beam_camera_um, F_DOUBLE3),
    FIELD(otf_session_options, pixel_size_um, F_DOUBLE),
    FIELD(otf_session_options, um_per_mm, F_DOUBLE),
    FIELD(otf_session_options, travel_min_um, F_DOUBLE3),
    FIELD(otf_session_options, travel_max_um, F_DOUBLE3),
    FIELD(otf_session_options, max_speed_um_s, F_DOUBLE),
    FIELD(otf_session_options, force_max_N, F_DOUBLE),
    FIELD(otf_session_options, damping_N_s_per_mm, F_DOUBLE),
    FIELD(otf_session_options, device_max_damping_N_s_per_mm, F_DOUBLE),
    FIELD(otf_session_options, haptic_stale_s, F_DOUBLE),
    FIELD(otf_session_options, stage_stale_s, F_DOUBLE),
    FIELD(otf_session_options, camera_stale_s, F_DOUBLE),
    FIELD(otf_session_options, period_s, F_DOUBLE),
    FIELD(otf_session_options, max_force_step_N, F_DOUBLE),
    FIELD(otf_session_options, max_tick_gap_s, F_DOUBLE),
    FIELD(otf_session_options, max_faulted_share, F_DOUBLE),
    FIELD(otf_session_options, bind_contact_s, F_DOUBLE),
    FIELD(otf_session_options, max_latency_s, F_DOUBLE),
    FIELD(otf_session_options, trap_capture_um, F_DOUBLE),
    FIELD(otf_session_options, reacquire_um, F_DOUBLE),
    FIELD(otf_session_options, confirm_frames, F_INT32),
    FIELD(otf_session_options, escape_missed_frames, F_INT32),
    FIELD(otf_session_options, max_missed_frames, F_INT32),
    FIELD(otf_session_options, feedback_mode, F_INT32),
    FIELD(otf_session_options, feedback_gain_N_per_pN, F_DOUBLE),
    FIELD(otf_session_options, trap_stiffness_pN_per_um, F_DOUBLE3),
    FIELD(otf_session_options, trap_escape_force_pN, F_DOUBLE),
    FIELD(otf_session_options, trap_radius_um, F_DOUBLE),
    FIELD(otf_session_options, trap_temperature_c, F_DOUBLE),
    FIELD(otf_session_options, trap_height_um, F_DOUBLE),
    FIELD(otf_session_options, detector_noise_um, F_DOUBLE),
    FIELD(otf_session_options, trap_force_drift_pN_per_sqrt_s, F_DOUBLE),
    FIELD(otf_session_options, bead_offset_stale_s, F_DOUBLE),
    FIELD(otf_session_options, escape_warning_nonlinearity, F_DOUBLE),
    FIELD(otf_session_options, escape_cue_amplitude_N, F_DOUBLE),
    FIELD(otf_session_options, escape_cue_frequency_hz, F_DOUBLE),
    FIELD(otf_session_options, escape_cue_duration_s, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t session_input_fields[] = {
    FIELD(otf_session_input, buttons, F_INT32),
    FIELD(otf_session_input, time_s, F_DOUBLE),
    FIELD(otf_session_input, stylus_mm, F_DOUBLE3),
    FIELD(otf_session_input, stylus_velocity_mm_s, F_DOUBLE3),
    FIELD(otf_session_input, haptic_age_s, F_DOUBLE),
    FIELD(otf_session_input, stage_age_s, F_DOUBLE),
    FIELD(otf_session_input, stage_measured_um, F_DOUBLE3),
    FIELD(otf_session_input, stage_measured_age_s, F_DOUBLE),
    FIELD(otf_session_input, stage_measured, F_INT32),
    FIELD(otf_session_input, haptic_status, F_INT32),
    FIELD(otf_session_input, stage_status, F_INT32),
    FIELD(otf_session_input, camera_status, F_INT32),
    FIELD(otf_session_input, bead_offset_um, F_DOUBLE3),
    FIELD(otf_session_input, bead_offset_time_s, F_DOUBLE),
    FIELD(otf_session_input, bead_offset_measured, F_INT32), {NULL, 0, F_DOUBLE}};
static const field_t session_output_fields[] = {
    FIELD(otf_session_output, flags, F_UINT32),
    FIELD(otf_session_output, force_N, F_DOUBLE3),
    FIELD(otf_session_output, stage_target_um, F_DOUBLE3),
    FIELD(otf_session_output, trapped_um, F_DOUBLE3),
    FIELD(otf_session_output, field_N, F_DOUBLE3),
    FIELD(otf_session_output, fixture_N, F_DOUBLE3),
    FIELD(otf_session_output, drag_N, F_DOUBLE3),
    FIELD(otf_session_output, lost_periods, F_UINT64),
    FIELD(otf_session_output, trap_force_pN, F_DOUBLE3),
    FIELD(otf_session_output, feedback_N, F_DOUBLE3), {NULL, 0, F_DOUBLE}};
static const field_t session_summary_fields[] = {
    FIELD(otf_session_summary, outcome, F_INT32),
    FIELD(otf_session_summary, valid, F_INT32),
    FIELD(otf_session_summary, invalid_reasons, F_UINT32),
    FIELD(otf_session_summary, failed_device, F_INT32),
    FIELD(otf_session_summary, failed_status, F_INT32),
    FIELD(otf_session_summary, trapped_id, F_INT32),
    FIELD(otf_session_summary, anchor_id, F_INT32),
    FIELD(otf_session_summary, ticks, F_UINT64),
    FIELD(otf_session_summary, trial_ticks, F_UINT64),
    FIELD(otf_session_summary, faulted_ticks, F_UINT64),
    FIELD(otf_session_summary, lost_periods, F_UINT64),
    FIELD(otf_session_summary, late_ticks, F_UINT64),
    FIELD(otf_session_summary, step_limited_ticks, F_UINT64),
    FIELD(otf_session_summary, frames, F_UINT64),
    FIELD(otf_session_summary, frames_refused, F_UINT64),
    FIELD(otf_session_summary, events_dropped, F_UINT64),
    FIELD(otf_session_summary, first_engage_s, F_DOUBLE),
    FIELD(otf_session_summary, outcome_s, F_DOUBLE),
    FIELD(otf_session_summary, last_tick_s, F_DOUBLE),
    FIELD(otf_session_summary, faulted_share, F_DOUBLE),
    FIELD(otf_session_summary, max_faulted_share, F_DOUBLE),
    FIELD(otf_session_summary, max_force_step_N, F_DOUBLE),
    FIELD(otf_session_summary, max_tick_gap_s, F_DOUBLE),
    FIELD(otf_session_summary, bead_offsets, F_UINT64),
    FIELD(otf_session_summary, bead_offsets_refused, F_UINT64),
    FIELD(otf_session_summary, passivity_ticks, F_UINT64),
    FIELD(otf_session_summary, escape_warnings, F_UINT64),
    FIELD(otf_session_summary, filter_delay_s, F_DOUBLE),
    FIELD(otf_session_summary, filter_noise_pN, F_DOUBLE),
    FIELD(otf_session_summary, brownian_force_pN, F_DOUBLE),
    FIELD(otf_session_summary, passivity_energy_mJ, F_DOUBLE),
    FIELD(otf_session_summary, passivity_min_energy_mJ, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t session_event_fields[] = {
    FIELD(otf_session_event, kind, F_INT32),
    FIELD(otf_session_event, device, F_INT32),
    FIELD(otf_session_event, status, F_INT32),
    FIELD(otf_session_event, sphere_id, F_INT32),
    FIELD(otf_session_event, time_s, F_DOUBLE),
    FIELD(otf_session_event, sequence, F_UINT64), {NULL, 0, F_DOUBLE}};
static const field_t teleop_input_fields[] = {
    FIELD(otf_teleop_input, faults, F_UINT32),
    FIELD(otf_teleop_input, time_s, F_DOUBLE),
    FIELD(otf_teleop_input, stylus_mm, F_DOUBLE3),
    FIELD(otf_teleop_input, stylus_velocity_mm_s, F_DOUBLE3),
    FIELD(otf_teleop_input, haptic_age_s, F_DOUBLE),
    FIELD(otf_teleop_input, stage_age_s, F_DOUBLE),
    FIELD(otf_teleop_input, camera_age_s, F_DOUBLE), {NULL, 0, F_DOUBLE}};
static const field_t teleop_output_fields[] = {
    FIELD(otf_teleop_output, flags, F_UINT32),
    FIELD(otf_teleop_output, force_N, F_DOUBLE3),
    FIELD(otf_teleop_output, stage_target_um, F_DOUBLE3),
    FIELD(otf_teleop_output, trapped_um, F_DOUBLE3),
    FIELD(otf_teleop_output, field_N, F_DOUBLE3),
    FIELD(otf_teleop_output, fixture_N, F_DOUBLE3),
    FIELD(otf_teleop_output, drag_N, F_DOUBLE3), {NULL, 0, F_DOUBLE}};

static const field_t vision_option_fields[] = {
    FIELD(otf_vision_options, threshold_policy, F_INT32),
    FIELD(otf_vision_options, pixel_size_um, F_DOUBLE),
    FIELD(otf_vision_options, min_radius_px, F_DOUBLE),
    FIELD(otf_vision_options, max_radius_px, F_DOUBLE),
    FIELD(otf_vision_options, threshold, F_DOUBLE),
    FIELD(otf_vision_options, classify_channel, F_INT32),
    FIELD(otf_vision_options, class_contrast, F_DOUBLE),
    FIELD(otf_vision_options, contrast, F_INT32),
    FIELD(otf_vision_options, refine, F_INT32), {NULL, 0, F_DOUBLE}};
static const field_t render_option_fields[] = {
    FIELD(otf_render_options, pixel_format, F_INT32),
    FIELD(otf_render_options, snr, F_DOUBLE),
    FIELD(otf_render_options, background_e, F_DOUBLE),
    FIELD(otf_render_options, read_noise_e, F_DOUBLE),
    FIELD(otf_render_options, gain_adu_per_e, F_DOUBLE),
    FIELD(otf_render_options, psf_sigma_px, F_DOUBLE),
    FIELD(otf_render_options, anchor_brightness, F_DOUBLE),
    FIELD(otf_render_options, noise, F_INT32),
    FIELD(otf_render_options, model, F_INT32),
    FIELD(otf_render_options, ring_width_px, F_DOUBLE),
    FIELD(otf_render_options, ring_ratio, F_DOUBLE), {NULL, 0, F_DOUBLE}};

/* Overwrites the defaults in *opts with the fields of the struct argument i, if given.
 * An unknown field name is an error that lists the known ones. */
static void arg_options(const args_t *a, int i, const field_t *table, void *opts) {
    const mxArray *s;
    int f;
    if (i >= a->nrhs) return;
    s = arg(a, i);
    if (!mxIsStruct(s) || mxGetNumberOfElements(s) != 1)
        fail_arg(a->command, "options must be a scalar struct");
    for (f = 0; f < mxGetNumberOfFields(s); ++f) {
        const char *name = mxGetFieldNameByNumber(s, f);
        const field_t *t;
        args_t one = {a->command, 1, NULL};
        const mxArray *value = mxGetFieldByNumber(s, 0, f);
        char *dst;
        for (t = table; t->name != NULL && strcmp(t->name, name) != 0; ++t) {}
        if (t->name == NULL) {
            char what[600];
            size_t used = (size_t)snprintf(what, sizeof what, "unknown option '%s'; the options are", name);
            for (t = table; t->name != NULL && used < sizeof what; ++t)
                used += (size_t)snprintf(what + used, sizeof what - used, " %s", t->name);
            fail_arg(a->command, what);
        }
        one.prhs = &value;
        dst = (char *)opts + t->offset;
        switch (t->type) {
            case F_DOUBLE: *(double *)dst = arg_double(&one, 0, name); break;
            case F_INT32: *(int32_t *)dst = (int32_t)arg_integer(&one, 0, name, -2147483648.0, 2147483647.0); break;
            case F_UINT32: *(uint32_t *)dst = (uint32_t)arg_integer(&one, 0, name, 0, 4294967295.0); break;
            case F_DOUBLE3: arg_vec3(&one, 0, name, (double *)dst); break;
            case F_SIZE: *(size_t *)dst = (size_t)arg_integer(&one, 0, name, 0, 9007199254740992.0); break;
            case F_UINT64: *(uint64_t *)dst = (uint64_t)arg_integer(&one, 0, name, 0, 9007199254740992.0); break;
        }
    }
}

/* Any struct with a field table as a MATLAB struct: options and results alike. */
static mxArray *options_out(const field_t *table, const void *opts) {
    int n = 0, f;
    const char *names[32];
    mxArray *s;
    for (n = 0; table[n].name != NULL; ++n) names[n] = table[n].name;
    s = mxCreateStructMatrix(1, 1, n, names);
    for (f = 0; f < n; ++f) {
        const char *src = (const char *)opts + table[f].offset;
        mxArray *v;
        switch (table[f].type) {
            case F_DOUBLE: v = mxCreateDoubleScalar(*(const double *)src); break;
            case F_INT32: v = mxCreateDoubleScalar(*(const int32_t *)src); break;
            case F_UINT32: v = mxCreateDoubleScalar(*(const uint32_t *)src); break;
            case F_SIZE: v = mxCreateDoubleScalar((double)*(const size_t *)src); break;
            case F_UINT64: v = mxCreateDoubleScalar((double)*(const uint64_t *)src); break;
            default: v = row3((const double *)src); break;
        }
        mxSetFieldByNumber(s, 0, f, v);
    }
    return s;
}

/* --- commands ----------------------------------------------------------------------- */

typedef void (*handler)(const args_t *a, mxArray *out[]);

#define HANDLE(i, K, T) ((T *)find_slot(a->command, arg(a, i), K, "handle")->ptr)
#define SLOT(i, K) find_slot(a->command, arg(a, i), K, "handle")

static void cmd_version(const args_t *a, mxArray *out[]) {
    (void)a;
    out[0] = mxCreateString(otf_version_string());
}

/* The enum members a caller passes, by their C names without OTF_, from the header itself. */
static void cmd_constants(const args_t *a, mxArray *out[]) {
    static const struct { const char *name; int value; } c[] = {
        {"FRAME_SAMPLE_UM", OTF_FRAME_SAMPLE_UM}, {"FRAME_IMAGE_PX", OTF_FRAME_IMAGE_PX},
        {"FRAME_HAPTIC_MM", OTF_FRAME_HAPTIC_MM},
        {"WALL_PARALLEL", OTF_WALL_PARALLEL}, {"WALL_PERPENDICULAR", OTF_WALL_PERPENDICULAR},
        {"ROLE_ANCHOR", OTF_ROLE_ANCHOR}, {"ROLE_MOBILE", OTF_ROLE_MOBILE},
        {"ROLE_OBSTACLE", OTF_ROLE_OBSTACLE}, {"ROLE_TRAPPED", OTF_ROLE_TRAPPED},
        {"INDEX_GRID", OTF_INDEX_GRID}, {"INDEX_NONE", OTF_INDEX_NONE},
        {"GOAL_PARABOLIC", OTF_GOAL_PARABOLIC}, {"GOAL_CONICAL", OTF_GOAL_CONICAL},
        {"OBSTACLE_CUBIC", OTF_OBSTACLE_CUBIC}, {"OBSTACLE_FIRAS", OTF_OBSTACLE_FIRAS},
        {"GUIDANCE_SATURATED", OTF_GUIDANCE_SATURATED},
        {"GUIDANCE_FIXTURE_ACTIVE", OTF_GUIDANCE_FIXTURE_ACTIVE},
        {"GUIDANCE_CONTACT", OTF_GUIDANCE_CONTACT}, {"GUIDANCE_ZEROED", OTF_GUIDANCE_ZEROED},
        {"GOVERNOR_SPEED_LIMITED", OTF_GOVERNOR_SPEED_LIMITED},
        {"GOVERNOR_TRAVEL_CLAMPED", OTF_GOVERNOR_TRAVEL_CLAMPED},
        {"GOVERNOR_DT_CLAMPED", OTF_GOVERNOR_DT_CLAMPED},
        {"PLAN_REACHED", OTF_PLAN_REACHED}, {"PLAN_STALLED", OTF_PLAN_STALLED},
        {"PLAN_DETOURED", OTF_PLAN_DETOURED}, {"PLAN_STEP_LIMIT", OTF_PLAN_STEP_LIMIT},
        {"PLAN_FALLBACK_NONE", OTF_PLAN_FALLBACK_NONE}, {"PLAN_FALLBACK_ASTAR", OTF_PLAN_FALLBACK_ASTAR},
        {"ESCAPE_NORMAL", OTF_ESCAPE_NORMAL}, {"ESCAPE_LOGISTIC", OTF_ESCAPE_LOGISTIC},
        {"PSD_DETECTOR_NONE", OTF_PSD_DETECTOR_NONE}, {"PSD_DETECTOR_DIODE", OTF_PSD_DETECTOR_DIODE},
        {"PSD_DETECTOR_CAMERA", OTF_PSD_DETECTOR_CAMERA},
        {"PSD_UNITS_UM", OTF_PSD_UNITS_UM}, {"PSD_UNITS_NM", OTF_PSD_UNITS_NM},
        {"PSD_UNITS_VOLTS", OTF_PSD_UNITS_VOLTS},
        {"TELEOP_FAULT_HAPTIC", OTF_TELEOP_FAULT_HAPTIC}, {"TELEOP_FAULT_STAGE", OTF_TELEOP_FAULT_STAGE},
        {"TELEOP_FAULT_CAMERA", OTF_TELEOP_FAULT_CAMERA}, {"TELEOP_FAULT_LOOP", OTF_TELEOP_FAULT_LOOP},
        {"TELEOP_STEP_LIMITED", OTF_TELEOP_STEP_LIMITED},
        {"OUTCOME_RUNNING", OTF_OUTCOME_RUNNING}, {"OUTCOME_NEVER_RAN", OTF_OUTCOME_NEVER_RAN},
        {"OUTCOME_BOUND", OTF_OUTCOME_BOUND}, {"OUTCOME_ESCAPED", OTF_OUTCOME_ESCAPED},
        {"OUTCOME_TIME_LIMIT", OTF_OUTCOME_TIME_LIMIT}, {"OUTCOME_DEVICE_FAILURE", OTF_OUTCOME_DEVICE_FAILURE},
        {"OUTCOME_INTERRUPTED", OTF_OUTCOME_INTERRUPTED},
        {"FINISH_TIME_LIMIT", OTF_FINISH_TIME_LIMIT}, {"FINISH_INTERRUPTED", OTF_FINISH_INTERRUPTED},
        {"FEEDBACK_GUIDANCE", OTF_FEEDBACK_GUIDANCE}, {"FEEDBACK_TRAP", OTF_FEEDBACK_TRAP},
        {"FEEDBACK_BOTH", OTF_FEEDBACK_BOTH},
        {"SESSION_TRAP_STALE", OTF_SESSION_TRAP_STALE},
        {"SESSION_ESCAPE_WARNING", OTF_SESSION_ESCAPE_WARNING},
        {"SESSION_PASSIVITY", OTF_SESSION_PASSIVITY},
        {"INVALID_FAULTED_SHARE", OTF_INVALID_FAULTED_SHARE}, {"INVALID_DEVICE_LOST", OTF_INVALID_DEVICE_LOST},
        {"INVALID_INTERRUPTED", OTF_INVALID_INTERRUPTED}, {"INVALID_NEVER_RAN", OTF_INVALID_NEVER_RAN},
        {"INVALID_RUNNING", OTF_INVALID_RUNNING},
        {"SESSION_LATE", OTF_SESSION_LATE}, {"SESSION_ESCAPED", OTF_SESSION_ESCAPED},
        {"SESSION_BOUND", OTF_SESSION_BOUND}, {"SESSION_FINISHED", OTF_SESSION_FINISHED},
        {"SESSION_NO_TASK", OTF_SESSION_NO_TASK},
        {"EVENT_ENGAGED", OTF_EVENT_ENGAGED}, {"EVENT_DISENGAGED", OTF_EVENT_DISENGAGED},
        {"EVENT_BOUND", OTF_EVENT_BOUND}, {"EVENT_ESCAPED", OTF_EVENT_ESCAPED}, {"EVENT_FAULT", OTF_EVENT_FAULT},
        {"EVENT_CLEARED", OTF_EVENT_CLEARED}, {"EVENT_SPHERE_ADDED", OTF_EVENT_SPHERE_ADDED},
        {"EVENT_SPHERE_LOST", OTF_EVENT_SPHERE_LOST}, {"EVENT_FINISHED", OTF_EVENT_FINISHED},
        {"SPHERE_IN_VIEW", OTF_SPHERE_IN_VIEW}, {"SPHERE_SEEN", OTF_SPHERE_SEEN}, {"SPHERE_HELD", OTF_SPHERE_HELD},
        {"TELEOP_ENGAGED", OTF_TELEOP_ENGAGED}, {"TELEOP_FAULTED", OTF_TELEOP_FAULTED},
        {"TELEOP_SATURATED", OTF_TELEOP_SATURATED}, {"TELEOP_SPEED_LIMITED", OTF_TELEOP_SPEED_LIMITED},
        {"TELEOP_TRAVEL_CLAMPED", OTF_TELEOP_TRAVEL_CLAMPED},
        {"PIXEL_GRAY8", OTF_PIXEL_GRAY8}, {"PIXEL_GRAY16", OTF_PIXEL_GRAY16},
        {"SPHERE_UNKNOWN", OTF_SPHERE_UNKNOWN}, {"SPHERE_ANCHOR", OTF_SPHERE_ANCHOR},
        {"SPHERE_MOBILE", OTF_SPHERE_MOBILE},
        {"CONTRAST_AUTO", OTF_CONTRAST_AUTO}, {"CONTRAST_BRIGHT", OTF_CONTRAST_BRIGHT},
        {"CONTRAST_DARK", OTF_CONTRAST_DARK}, {"CONTRAST_RING", OTF_CONTRAST_RING},
        {"REFINE_PROFILE", OTF_REFINE_PROFILE}, {"REFINE_RADIAL", OTF_REFINE_RADIAL}};
    const int n = (int)(sizeof c / sizeof c[0]);
    const char *names[sizeof c / sizeof c[0]];
    int i;
    (void)a;
    for (i = 0; i < n; ++i) names[i] = c[i].name;
    out[0] = mxCreateStructMatrix(1, 1, n, names);
    for (i = 0; i < n; ++i) mxSetFieldByNumber(out[0], 0, i, mxCreateDoubleScalar(c[i].value));
}

static void cmd_strerror(const args_t *a, mxArray *out[]) {
    out[0] = mxCreateString(otf_strerror((int)arg_integer(a, 0, "status", -2147483648.0, 2147483647.0)));
}

/* physics: pure functions of scalars */
static void cmd_physics(const args_t *a, mxArray *out[]) {
    double v = 0, x0 = arg_double(a, 0, "argument 1");
    const char *c = a->command;
    int st;
    if (strcmp(c, "physics_water_viscosity") == 0) st = otf_physics_water_viscosity(&v, x0);
    else if (strcmp(c, "physics_stokes_drag") == 0) st = otf_physics_stokes_drag(&v, x0, arg_double(a, 1, "viscosity_pa_s"));
    else if (strcmp(c, "physics_wall_factor") == 0)
        st = otf_physics_wall_factor(&v, (int)arg_integer(a, 0, "wall_motion", 0, 1), arg_double(a, 1, "radius_um"), arg_double(a, 2, "height_um"));
    else if (strcmp(c, "physics_escape_force") == 0)
        st = otf_physics_escape_force(&v, x0, arg_double(a, 1, "radius_um"), arg_double(a, 2, "viscosity_pa_s"));
    else
        st = otf_physics_max_safe_speed(&v, x0, arg_double(a, 1, "radius_um"), arg_double(a, 2, "height_um"));
    check(st, c, NULL);
    out[0] = mxCreateDoubleScalar(v);
}

static void cmd_free(const args_t *a, mxArray *out[]) {
    static const struct { const char *command; kind_t kind; } frees[] = {
        {"frames_free", KIND_FRAMES}, {"scene_free", KIND_SCENE},
        {"guidance_free", KIND_GUIDANCE}, {"governor_free", KIND_GOVERNOR},
        {"trap_free", KIND_TRAP}, {"teleop_free", KIND_TELEOP}, {"session_free", KIND_SESSION},
        {"detector_free", KIND_DETECTOR}};
    size_t k;
    (void)out;
    for (k = 0; strcmp(frees[k].command, a->command) != 0; ++k) {}
    {
        slot_t *s = find_slot(a->command, arg(a, 0), frees[k].kind, "handle");
        kinds[s->kind].free_fn(s->ptr);
        s->ptr = NULL;
    }
}

/* frames */
static void cmd_frames_new(const args_t *a, mxArray *out[]) {
    otf_frames_options o;
    otf_frames *f = NULL;
    check(otf_frames_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 0, frames_fields, &o);
    check(otf_frames_new(&f, &o), a->command, NULL);
    out[0] = new_handle(KIND_FRAMES, f);
}

static void cmd_frames_get_options(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_FRAMES);
    otf_frames_options o;
    o.struct_size = sizeof o;
    check(otf_frames_get_options(&o, (otf_frames *)s->ptr), a->command, s);
    out[0] = options_out(frames_fields, &o);
}

static void cmd_frames_scale(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_FRAMES);
    double v;
    check(otf_frames_scale(&v, (otf_frames *)s->ptr, (int)arg_integer(a, 1, "from_frame", 0, 2),
                           (int)arg_integer(a, 2, "to_frame", 0, 2)), a->command, s);
    out[0] = mxCreateDoubleScalar(v);
}

static void cmd_frames_convert(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_FRAMES);
    const int from = (int)arg_integer(a, 1, "from_frame", 0, 2), to = (int)arg_integer(a, 2, "to_frame", 0, 2);
    size_t n;
    double *xyz = arg_points(a, 3, "xyz", &n);
    check(otf_frames_convert(xyz, n, (otf_frames *)s->ptr, from, to, xyz, n), a->command, s);
    out[0] = points_out(xyz, n);
    mxFree(xyz);
}

static void cmd_frames_force(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_FRAMES);
    const double x = arg_double(a, 1, "force");
    double v;
    check(strcmp(a->command, "frames_display_force") == 0
              ? otf_frames_display_force(&v, (otf_frames *)s->ptr, x)
              : otf_frames_particle_force(&v, (otf_frames *)s->ptr, x), a->command, s);
    out[0] = mxCreateDoubleScalar(v);
}

/* scene */
static void cmd_scene_new(const args_t *a, mxArray *out[]) {
    otf_scene_options o;
    otf_scene *sc = NULL;
    check(otf_scene_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 0, scene_fields, &o);
    check(otf_scene_new(&sc, &o), a->command, NULL);
    out[0] = new_handle(KIND_SCENE, sc);
}

static int32_t arg_id(const args_t *a, int i) {
    return (int32_t)arg_integer(a, i, "id", -2147483648.0, 2147483647.0);
}

static void cmd_scene_edit(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SCENE);
    otf_scene *sc = (otf_scene *)s->ptr;
    const char *c = a->command;
    double p[3], q[3];
    int st;
    (void)out;
    if (strcmp(c, "scene_add_sphere") == 0) {
        const int32_t id = arg_id(a, 1), role = (int32_t)arg_integer(a, 2, "role", -2147483648.0, 2147483647.0);
        arg_vec3(a, 3, "center_um", p);
        st = otf_scene_add_sphere(sc, id, role, p, arg_double(a, 4, "radius_um"));
    } else if (strcmp(c, "scene_add_capsule") == 0) {
        arg_vec3(a, 2, "end_a_um", p);
        arg_vec3(a, 3, "end_b_um", q);
        st = otf_scene_add_capsule(sc, arg_id(a, 1), p, q, arg_double(a, 4, "radius_um"));
    } else if (strcmp(c, "scene_add_box") == 0) {
        arg_vec3(a, 2, "center_um", p);
        arg_vec3(a, 3, "half_extent_um", q);
        st = otf_scene_add_box(sc, arg_id(a, 1), p, q);
    } else if (strcmp(c, "scene_move") == 0) {
        arg_vec3(a, 2, "center_um", p);
        st = otf_scene_move(sc, arg_id(a, 1), p);
    } else if (strcmp(c, "scene_remove") == 0) {
        st = otf_scene_remove(sc, arg_id(a, 1));
    } else if (strcmp(c, "scene_set_trapped") == 0) {
        st = otf_scene_set_trapped(sc, arg_id(a, 1));
    } else if (strcmp(c, "scene_set_goal") == 0) {
        arg_vec3(a, 1, "goal_um", p);
        st = otf_scene_set_goal(sc, p);
    } else if (strcmp(c, "scene_set_pattern") == 0) {
        const mxArray *angles = arg(a, 2);
        if (!is_real_double(angles) || mxGetNumberOfDimensions(angles) != 2 ||
            (mxGetM(angles) > 1 && mxGetN(angles) > 1))
            fail_arg(c, "angles_deg must be a real double vector");
        st = otf_scene_set_pattern(sc, arg_id(a, 1), mxGetPr(angles), mxGetNumberOfElements(angles));
    } else if (strcmp(c, "scene_select_site") == 0) {
        st = otf_scene_select_site(sc, (size_t)arg_integer(a, 1, "index", 0, 4294967295.0));
    } else {
        st = otf_scene_commit(sc);
    }
    check(st, c, s);
}

static void cmd_scene_binding_sites(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SCENE);
    size_t capacity = 16, n = 0;
    for (;;) {
        double *xyz = (double *)mxMalloc(3 * capacity * sizeof(double));
        const int st = otf_scene_binding_sites(xyz, capacity, &n, (otf_scene *)s->ptr);
        if (st == OTF_E_CAPACITY && capacity < ((size_t)1 << 24)) {
            mxFree(xyz);
            capacity *= 2;
            continue;
        }
        check(st, a->command, s);
        out[0] = points_out(xyz, n);
        mxFree(xyz);
        return;
    }
}

static void cmd_scene_contacts(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SCENE);
    double c[3];
    const double r = (arg_vec3(a, 1, "center_um", c), arg_double(a, 2, "radius_um"));
    size_t capacity = 16, n = 0, k;
    for (;;) {
        int32_t *ids = (int32_t *)mxMalloc(capacity * sizeof(int32_t));
        double *depth = (double *)mxMalloc(capacity * sizeof(double));
        double *normal = (double *)mxMalloc(3 * capacity * sizeof(double));
        const int st = otf_scene_contacts(ids, depth, normal, capacity, &n, (otf_scene *)s->ptr, c, r);
        if (st == OTF_E_CAPACITY && capacity < ((size_t)1 << 24)) {
            mxFree(ids);
            mxFree(depth);
            mxFree(normal);
            capacity *= 2;
            continue;
        }
        check(st, a->command, s);
        out[0] = mxCreateDoubleMatrix(n, 1, mxREAL);
        out[1] = mxCreateDoubleMatrix(n, 1, mxREAL);
        for (k = 0; k < n; ++k) {
            mxGetPr(out[0])[k] = ids[k];
            mxGetPr(out[1])[k] = depth[k];
        }
        out[2] = points_out(normal, n);
        mxFree(ids);
        mxFree(depth);
        mxFree(normal);
        return;
    }
}

/* guidance */
static void cmd_guidance_new(const args_t *a, mxArray *out[]) {
    otf_scene *sc = HANDLE(0, KIND_SCENE, otf_scene);
    otf_frames *fr = HANDLE(1, KIND_FRAMES, otf_frames);
    otf_guidance_options o;
    otf_guidance *g = NULL;
    check(otf_guidance_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 2, guidance_fields, &o);
    check(otf_guidance_new(&g, sc, fr, &o), a->command, NULL);
    out[0] = new_handle(KIND_GUIDANCE, g);
}

static void cmd_guidance_get_options(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_GUIDANCE);
    otf_guidance_options o;
    o.struct_size = sizeof o;
    check(otf_guidance_get_options(&o, (otf_guidance *)s->ptr), a->command, s);
    out[0] = options_out(guidance_fields, &o);
}

static void cmd_guidance_clutch(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_GUIDANCE);
    (void)out;
    check(strcmp(a->command, "guidance_engage") == 0
              ? otf_guidance_engage((otf_guidance *)s->ptr, arg_double(a, 1, "time_s"))
              : otf_guidance_disengage((otf_guidance *)s->ptr), a->command, s);
}

static void cmd_guidance_evaluate(const args_t *a, mxArray *out[]) {
    static const char *names[] = {"total_N", "field_N", "fixture_N", "drag_N", "potential_N_mm",
                                  "ramp", "unsaturated_N", "flags"};
    slot_t *s = SLOT(0, KIND_GUIDANCE);
    double p[3], v[3];
    otf_guidance_forces f;
    mxArray *r;
    arg_vec3(a, 1, "trapped_um", p);
    arg_vec3(a, 2, "stylus_velocity_mm_s", v);
    f.struct_size = sizeof f;
    check(otf_guidance_evaluate(&f, (otf_guidance *)s->ptr, p, v, arg_double(a, 3, "time_s")), a->command, s);
    r = mxCreateStructMatrix(1, 1, 8, names);
    mxSetField(r, 0, "total_N", row3(f.total_N));
    mxSetField(r, 0, "field_N", row3(f.field_N));
    mxSetField(r, 0, "fixture_N", row3(f.fixture_N));
    mxSetField(r, 0, "drag_N", row3(f.drag_N));
    mxSetField(r, 0, "potential_N_mm", mxCreateDoubleScalar(f.potential_N_mm));
    mxSetField(r, 0, "ramp", mxCreateDoubleScalar(f.ramp));
    mxSetField(r, 0, "unsaturated_N", mxCreateDoubleScalar(f.unsaturated_N));
    mxSetField(r, 0, "flags", mxCreateDoubleScalar(f.flags));
    out[0] = r;
}

/* The field at N points (one point is a 1-by-3 matrix): forces N-by-3, potentials N-by-1. */
static void cmd_guidance_field(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_GUIDANCE);
    size_t n, k;
    double *xyz = arg_points(a, 1, "points_um", &n);
    double *force = (double *)mxMalloc(3 * n * sizeof(double) + 1);
    out[1] = mxCreateDoubleMatrix(n, 1, mxREAL);
    for (k = 0; k < n; ++k)
        check(otf_guidance_field(force + 3 * k, mxGetPr(out[1]) + k, (otf_guidance *)s->ptr, xyz + 3 * k),
              a->command, s);
    out[0] = points_out(force, n);
    mxFree(force);
    mxFree(xyz);
}

static void cmd_guidance_damping(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_GUIDANCE);
    double v;
    check(otf_guidance_damping(&v, (otf_guidance *)s->ptr), a->command, s);
    out[0] = mxCreateDoubleScalar(v);
}

/* governor */
static void cmd_governor_new(const args_t *a, mxArray *out[]) {
    otf_governor_options o;
    otf_governor *g = NULL;
    double start[3];
    arg_vec3(a, 0, "start_um", start);
    check(otf_governor_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 1, governor_fields, &o);
    check(otf_governor_new(&g, start, &o), a->command, NULL);
    out[0] = new_handle(KIND_GOVERNOR, g);
}

static void cmd_governor_step(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_GOVERNOR);
    double t[3], stage[3];
    uint32_t flags;
    arg_vec3(a, 1, "target_um", t);
    check(otf_governor_step(stage, &flags, (otf_governor *)s->ptr, t, arg_double(a, 2, "dt_s")), a->command, s);
    out[0] = row3(stage);
    out[1] = mxCreateDoubleScalar(flags);
}

static void cmd_governor_position(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_GOVERNOR);
    double p[3];
    if (strcmp(a->command, "governor_reset") == 0) {
        arg_vec3(a, 1, "position_um", p);
        check(otf_governor_reset((otf_governor *)s->ptr, p), a->command, s);
        return;
    }
    check(otf_governor_position(p, (otf_governor *)s->ptr), a->command, s);
    out[0] = row3(p);
}

/* planner */
static void cmd_plan_path(const args_t *a, mxArray *out[]) {
    static const char *names[] = {"points_um", "outcome", "iterations", "length_um", "end_um"};
    slot_t *s = SLOT(0, KIND_GUIDANCE);
    double start[3];
    otf_plan_options o;
    otf_plan_result r;
    size_t capacity = 1024;
    arg_vec3(a, 1, "start_um", start);
    check(otf_plan_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 2, plan_fields, &o);
    for (;;) {
        double *xyz = (double *)mxMalloc(3 * capacity * sizeof(double));
        int st;
        r.struct_size = sizeof r;
        st = otf_plan_path(xyz, capacity, &r, (otf_guidance *)s->ptr, start, &o);
        if (st == OTF_E_CAPACITY && capacity < ((size_t)1 << 24)) {
            mxFree(xyz);
            capacity *= 2;
            continue;
        }
        check(st, a->command, s);
        out[0] = mxCreateStructMatrix(1, 1, 5, names);
        mxSetField(out[0], 0, "points_um", points_out(xyz, r.vertex_count));
        mxSetField(out[0], 0, "outcome", mxCreateDoubleScalar(r.outcome));
        mxSetField(out[0], 0, "iterations", mxCreateDoubleScalar(r.iterations));
        mxSetField(out[0], 0, "length_um", mxCreateDoubleScalar(r.length_um));
        mxSetField(out[0], 0, "end_um", row3(r.end_um));
        mxFree(xyz);
        return;
    }
}

/* A real double vector (row, column or empty), read in place: *count elements. */
static const double *arg_vector(const args_t *a, int i, const char *name, size_t *count) {
    char what[160];
    const mxArray *m = arg(a, i);
    if (!is_real_double(m) || mxGetNumberOfDimensions(m) != 2 || (mxGetM(m) > 1 && mxGetN(m) > 1)) {
        snprintf(what, sizeof what, "%s must be a real double vector", name);
        fail_arg(a->command, what);
    }
    *count = mxGetNumberOfElements(m);
    return mxGetPr(m);
}

/* Vectors that one C count covers must have one length. */
static void same_length(const args_t *a, size_t n, size_t m, const char *names) {
    char what[200];
    if (n == m) return;
    snprintf(what, sizeof what, "%s must have one length (%lu and %lu)", names, (unsigned long)n,
             (unsigned long)m);
    fail_arg(a->command, what);
}

static mxArray *column(const double *v, size_t n) {
    mxArray *m = mxCreateDoubleMatrix(n, 1, mxREAL);
    if (n > 0) memcpy(mxGetPr(m), v, n * sizeof(double));
    return m;
}

/* trap */
static void cmd_trap_new(const args_t *a, mxArray *out[]) {
    otf_trap_options o;
    otf_trap *t = NULL;
    check(otf_trap_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 0, trap_fields, &o);
    check(otf_trap_new(&t, &o), a->command, NULL);
    out[0] = new_handle(KIND_TRAP, t);
}

static void cmd_trap_get_options(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_TRAP);
    otf_trap_options o;
    o.struct_size = sizeof o;
    check(otf_trap_get_options(&o, (otf_trap *)s->ptr), a->command, s);
    out[0] = options_out(trap_fields, &o);
}

/* Restoring force or drag at N points: N-by-3 in, N-by-3 out. */
static void cmd_trap_per_point(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_TRAP);
    size_t n;
    double *xyz = arg_points(a, 1, strcmp(a->command, "trap_drag") == 0 ? "stage_velocity_um_s" : "offset_um", &n);
    double *f = (double *)mxMalloc(3 * n * sizeof(double) + 1);
    check(strcmp(a->command, "trap_drag") == 0
              ? otf_trap_drag(f, n, (otf_trap *)s->ptr, xyz, n)
              : otf_trap_restoring_force(f, n, (otf_trap *)s->ptr, xyz, n), a->command, s);
    out[0] = points_out(f, n);
    mxFree(f);
    mxFree(xyz);
}

static void cmd_trap_seed(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_TRAP);
    (void)out;
    /* Seeds held exactly in a double: whole numbers up to 2^53. */
    check(otf_trap_seed((otf_trap *)s->ptr, (uint64_t)arg_integer(a, 1, "seed", 0, 9007199254740992.0)),
          a->command, s);
}

static void cmd_trap_step(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_TRAP);
    double d[3], v[3];
    arg_vec3(a, 1, "offset_um", d);
    arg_vec3(a, 2, "stage_velocity_um_s", v);
    check(otf_trap_step(d, 1, (otf_trap *)s->ptr, d, v, arg_double(a, 3, "dt_s")), a->command, s);
    out[0] = row3(d);
}

static void cmd_trap_escaped(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_TRAP);
    double d[3];
    int32_t e;
    arg_vec3(a, 1, "offset_um", d);
    check(otf_trap_escaped(&e, (otf_trap *)s->ptr, d), a->command, s);
    out[0] = mxCreateLogicalScalar(e != 0);
}

/* learning */
static void cmd_learning_fit_curve(const args_t *a, mxArray *out[]) {
    size_t n, m;
    const double *x = arg_vector(a, 0, "trial", &n), *y = arg_vector(a, 1, "value", &m);
    otf_learning_fit fit;
    same_length(a, n, m, "trial and value");
    fit.struct_size = sizeof fit;
    check(otf_learning_fit_curve(&fit, x, y, n, a->nrhs > 2 ? arg_double(a, 2, "relative_tolerance") : 0.05),
          a->command, NULL);
    out[0] = options_out(learning_fields, &fit);
}

/* calibration */
static void cmd_escape_options(const args_t *a, mxArray *out[]) {
    otf_escape_options o;
    check(otf_escape_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 0, escape_fields, &o);
    out[0] = options_out(escape_fields, &o);
}

static void cmd_escape_calibrate(const args_t *a, mxArray *out[]) {
    static const char *names[] = {"t_s", "stage_velocity_um_s", "offset_x_um", "offset_y_um"};
    const double *col[4];
    size_t n, m, k;
    const double *ramp_d = arg_vector(a, 0, "ramp", &n);
    int32_t *ramp;
    double *per_ramp;
    otf_escape_options o;
    otf_escape_result r;
    for (k = 0; k < 4; ++k) {
        col[k] = arg_vector(a, (int)k + 1, names[k], &m);
        same_length(a, n, m, "ramp, t_s, stage_velocity_um_s, offset_x_um and offset_y_um");
    }
    check(otf_escape_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 5, escape_fields, &o);
    ramp = (int32_t *)mxMalloc(n * sizeof(int32_t) + 1);
    for (k = 0; k < n; ++k) {
        if (!(ramp_d[k] == floor(ramp_d[k]) && fabs(ramp_d[k]) <= 2147483647.0))
            fail_arg(a->command, "ramp ids must be whole numbers");
        ramp[k] = (int32_t)ramp_d[k];
    }
    /* At most one escape speed per sample's ramp: n is always enough. */
    per_ramp = (double *)mxMalloc(n * sizeof(double) + 1);
    r.struct_size = sizeof r;
    check(otf_escape_calibrate(&r, per_ramp, n, &o, ramp, col[0], col[1], col[2], col[3], n),
          a->command, NULL);
    out[0] = options_out(escape_result_fields, &r);
    out[1] = column(per_ramp, (size_t)r.ramp_count);
    mxFree(per_ramp);
    mxFree(ramp);
}

static void cmd_escape_trap_options(const args_t *a, mxArray *out[]) {
    otf_escape_result r;
    otf_escape_options e;
    otf_trap_options t;
    memset(&r, 0, sizeof r);
    r.struct_size = sizeof r;
    arg_options(a, 0, escape_result_fields, &r);
    check(otf_escape_options_init(&e, sizeof e), a->command, NULL);
    arg_options(a, 1, escape_fields, &e);
    check(otf_trap_options_init(&t, sizeof t), a->command, NULL);
    arg_options(a, 2, trap_fields, &t);
    check(otf_escape_trap_options(&t, &r, &e), a->command, NULL);
    out[0] = options_out(trap_fields, &t);
}

static void cmd_height_fit_escapes(const args_t *a, mxArray *out[]) {
    size_t n, m;
    const double r_um = arg_double(a, 0, "radius_um");
    const double *h = arg_vector(a, 1, "nominal_height_um", &n), *v = arg_vector(a, 2, "escape_velocity_um_s", &m);
    otf_height_fit fit;
    same_length(a, n, m, "nominal_height_um and escape_velocity_um_s");
    out[1] = mxCreateDoubleMatrix(n, 1, mxREAL);
    fit.struct_size = sizeof fit;
    check(otf_height_fit_escapes(&fit, mxGetPr(out[1]), n, r_um, h, v, n), a->command, NULL);
    out[0] = options_out(height_fields, &fit);
}

static void cmd_psd_options(const args_t *a, mxArray *out[]) {
    otf_psd_options o;
    check(otf_psd_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 0, psd_fields, &o);
    out[0] = options_out(psd_fields, &o);
}

static void cmd_psd(const args_t *a, mxArray *out[]) {
    size_t n, count = 0;
    const double *x = arg_vector(a, 0, "x_um", &n);
    const double rate = arg_double(a, 1, "sample_rate_hz");
    otf_psd_options o;
    check(otf_psd_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 2, psd_fields, &o);
    if (strcmp(a->command, "psd_calibrate") == 0) {
        otf_psd_result r;
        r.struct_size = sizeof r;
        check(otf_psd_calibrate(&r, &o, x, n, rate), a->command, NULL);
        out[0] = options_out(psd_result_fields, &r);
        return;
    }
    check(otf_psd_spectrum(NULL, NULL, NULL, 0, &count, &o, x, n, rate), a->command, NULL);
    out[0] = mxCreateDoubleMatrix(count, 1, mxREAL);
    out[1] = mxCreateDoubleMatrix(count, 1, mxREAL);
    out[2] = mxCreateDoubleMatrix(count, 1, mxREAL);
    check(otf_psd_spectrum(mxGetPr(out[0]), mxGetPr(out[1]), mxGetPr(out[2]), count, &count, &o, x,
                           n, rate), a->command, NULL);
}

/* metrics */
static void cmd_metrics_trial(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SCENE);
    size_t n, m;
    const double *t = arg_vector(a, 1, "t_s", &n);
    double *xyz = arg_points(a, 2, "trapped_xyz_um", &m);
    otf_trial_metrics r;
    same_length(a, n, m, "t_s and the rows of trapped_xyz_um");
    r.struct_size = sizeof r;
    check(otf_metrics_trial(&r, (otf_scene *)s->ptr, t, xyz, n), a->command, NULL);
    mxFree(xyz);
    out[0] = options_out(metrics_fields, &r);
}

/* teleop */
static void cmd_teleop_new(const args_t *a, mxArray *out[]) {
    otf_guidance *g = HANDLE(0, KIND_GUIDANCE, otf_guidance);
    otf_governor *gov = HANDLE(1, KIND_GOVERNOR, otf_governor);
    otf_frames *fr = HANDLE(2, KIND_FRAMES, otf_frames);
    otf_teleop_options o;
    otf_teleop *t = NULL;
    check(otf_teleop_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 3, teleop_fields, &o);
    check(otf_teleop_new(&t, g, gov, fr, &o), a->command, NULL);
    out[0] = new_handle(KIND_TELEOP, t); /* it keeps its guidance and governor alive */
}

static void cmd_teleop_engage(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_TELEOP);
    double stylus[3];
    (void)out;
    if (strcmp(a->command, "teleop_disengage") == 0) {
        check(otf_teleop_disengage((otf_teleop *)s->ptr), a->command, s);
        return;
    }
    arg_vec3(a, 1, "stylus_mm", stylus);
    check(otf_teleop_engage((otf_teleop *)s->ptr, stylus, arg_double(a, 2, "time_s")), a->command, s);
}

static void cmd_teleop_tick(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_TELEOP);
    otf_teleop_input in;
    otf_teleop_output o;
    memset(&in, 0, sizeof in);
    in.struct_size = sizeof in;
    arg_options(a, 1, teleop_input_fields, &in);
    o.struct_size = sizeof o;
    check(otf_teleop_tick(&o, (otf_teleop *)s->ptr, &in), a->command, s);
    out[0] = options_out(teleop_output_fields, &o);
}

/* --- vision: one-shot detection and the synthetic camera ------------------------------ */

/* A uint8 or uint16 H-by-W matrix as a row-major C frame (MATLAB stores columns): the
 * caller mxFree's the copy. x is the column, y the row, both from 0 at the first pixel. */
static void *arg_frame(const args_t *a, int i, int32_t *width, int32_t *height, int32_t *format) {
    const mxArray *m = arg(a, i);
    size_t rows, cols, r, c, bytes;
    unsigned char *copy;
    if ((!mxIsUint8(m) && !mxIsUint16(m)) || mxIsComplex(m) || mxGetNumberOfDimensions(m) != 2 ||
        mxGetNumberOfElements(m) == 0)
        fail_arg(a->command, "the frame must be a non-empty 2-D uint8 or uint16 matrix");
    rows = mxGetM(m);
    cols = mxGetN(m);
    if (rows > 65536 || cols > 65536) fail_arg(a->command, "the frame is larger than 65536 px on a side");
    bytes = mxIsUint8(m) ? 1 : 2;
    copy = (unsigned char *)mxMalloc(rows * cols * bytes);
    for (c = 0; c < cols; ++c)
        for (r = 0; r < rows; ++r)
            memcpy(copy + (r * cols + c) * bytes, (const unsigned char *)mxGetData(m) + (c * rows + r) * bytes, bytes);
    *width = (int32_t)cols;
    *height = (int32_t)rows;
    *format = bytes == 1 ? OTF_PIXEL_GRAY8 : OTF_PIXEL_GRAY16;
    return copy;
}

/* spheres = vision_detect(frame[, options]): a struct array, one element per sphere. */
static void cmd_vision_detect(const args_t *a, mxArray *out[]) {
    static const char *names[] = {"id", "kind", "x_px", "y_px", "radius_px", "x_um", "y_um", "radius_um",
                                  "intensity", "sigma_px", "sigma_radius_px", "model", "flags", "quality"};
    int32_t width, height, format;
    void *pixels = arg_frame(a, 0, &width, &height, &format);
    otf_vision_options opts;
    otf_vision *vision = NULL;
    otf_sphere *spheres;
    size_t count = 0, k;
    int status;
    check(otf_vision_options_init(&opts, sizeof opts), a->command, NULL);
    arg_options(a, 1, vision_option_fields, &opts);
    check(otf_vision_new(&vision, &opts), a->command, NULL);
    status = otf_vision_detect(&count, vision, pixels, width, height,
                               (size_t)width * (format == OTF_PIXEL_GRAY8 ? 1 : 2), format);
    mxFree(pixels);
    if (status != OTF_OK) {
        char message[1024];
        otf_vision_last_error_copy(message, sizeof message, vision);
        otf_vision_free(vision);
        mexErrMsgIdAndTxt(status_id(status), "%s [%s, %d]", message, status_id(status) + 8, status);
    }
    spheres = (otf_sphere *)mxCalloc(count > 0 ? count : 1, sizeof *spheres);
    for (k = 0; k < count; ++k) spheres[k].struct_size = sizeof *spheres;
    status = count > 0 ? otf_vision_spheres(spheres, count, vision, sizeof *spheres) : OTF_OK;
    otf_vision_free(vision);
    check(status, a->command, NULL);
    out[0] = mxCreateStructMatrix(1, count, 14, names);
    for (k = 0; k < count; ++k) {
        const otf_sphere *s = &spheres[k];
        const double v[14] = {s->id, s->kind, s->x_px, s->y_px, s->radius_px, s->x_um, s->y_um, s->radius_um,
                              s->intensity, s->sigma_px, s->sigma_radius_px, s->model, s->flags, s->quality};
        int f;
        for (f = 0; f < 14; ++f) mxSetFieldByNumber(out[0], k, f, mxCreateDoubleScalar(v[f]));
    }
    mxFree(spheres);
}

/* An N-by-4 matrix [x_px y_px radius_px kind] as sphere records (mxCalloc'd). */
static otf_sphere *arg_spheres(const args_t *a, int i, size_t *count) {
    const mxArray *m = arg(a, i);
    otf_sphere *spheres;
    size_t n, k;
    if (!is_real_double(m) || mxGetNumberOfDimensions(m) != 2 || (mxGetN(m) != 4 && mxGetNumberOfElements(m) != 0))
        fail_arg(a->command, "spheres must be a real double N-by-4 matrix [x_px y_px radius_px kind]");
    n = mxGetNumberOfElements(m) == 0 ? 0 : mxGetM(m);
    spheres = (otf_sphere *)mxCalloc(n > 0 ? n : 1, sizeof *spheres);
    for (k = 0; k < n; ++k) {
        spheres[k].struct_size = sizeof *spheres;
        spheres[k].x_px = mxGetPr(m)[k];
        spheres[k].y_px = mxGetPr(m)[n + k];
        spheres[k].radius_px = mxGetPr(m)[2 * n + k];
        spheres[k].kind = (int32_t)mxGetPr(m)[3 * n + k];
    }
    *count = n;
    return spheres;
}

/* frame = vision_render(spheres, width, height[, options]): spheres is N-by-4, rows
 * [x_px y_px radius_px kind]; the frame is uint16 (uint8 with pixel_format 8). */
static void cmd_vision_render(const args_t *a, mxArray *out[]) {
    const int32_t width = (int32_t)arg_integer(a, 1, "width", 1, 65536);
    const int32_t height = (int32_t)arg_integer(a, 2, "height", 1, 65536);
    otf_render_options opts;
    otf_sphere *spheres;
    size_t n, r, c, bytes;
    unsigned char *frame;
    int status;
    check(otf_render_options_init(&opts, sizeof opts), a->command, NULL);
    arg_options(a, 3, render_option_fields, &opts);
    bytes = opts.pixel_format == OTF_PIXEL_GRAY8 ? 1 : 2;
    spheres = arg_spheres(a, 0, &n);
    frame = (unsigned char *)mxMalloc((size_t)width * (size_t)height * bytes);
    status = otf_vision_render(frame, (size_t)width * (size_t)height * bytes, width, height, (size_t)width * bytes,
                               &opts, spheres, n, sizeof *spheres);
    mxFree(spheres);
    if (status != OTF_OK) mxFree(frame);
    check(status, a->command, NULL);
    out[0] = mxCreateNumericMatrix((size_t)height, (size_t)width, bytes == 1 ? mxUINT8_CLASS : mxUINT16_CLASS, mxREAL);
    for (r = 0; r < (size_t)height; ++r)
        for (c = 0; c < (size_t)width; ++c)
            memcpy((unsigned char *)mxGetData(out[0]) + (c * (size_t)height + r) * bytes,
                   frame + (r * (size_t)width + c) * bytes, bytes);
    mxFree(frame);
}

/* --- the rig session (otforce/session.h) ---------------------------------------------- */

/* session = session_new(stage_um, options[, escape]): escape, a result of escape_calibrate,
 * sets the speed limit and the damping. */
static void cmd_session_new(const args_t *a, mxArray *out[]) {
    double stage[3];
    otf_session_options o;
    otf_session *s = NULL;
    arg_vec3(a, 0, "stage_um", stage);
    check(otf_session_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 1, session_fields, &o);
    if (a->nrhs > 2) {
        otf_escape_result e;
        memset(&e, 0, sizeof e);
        e.struct_size = sizeof e;
        arg_options(a, 2, escape_result_fields, &e);
        check(otf_session_options_from_escape(&o, &e), a->command, NULL);
    }
    check(otf_session_new(&s, stage, &o), a->command, NULL);
    out[0] = new_handle(KIND_SESSION, s);
}

/* An optional stage position argument: NaN (from the session's history) when absent. */
static void arg_stage(const args_t *a, int i, double stage[3]) {
    stage[0] = stage[1] = stage[2] = mxGetNaN();
    if (i < a->nrhs) arg_vec3(a, i, "stage_um", stage);
}

/* count = session_frame(session, frame, exposure_time_s[, stage_um]) */
static void cmd_session_frame(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SESSION);
    int32_t width, height, format;
    const double exposure = arg_double(a, 2, "exposure_time_s");
    double stage[3];
    size_t count = 0;
    void *pixels;
    int status;
    arg_stage(a, 3, stage);
    pixels = arg_frame(a, 1, &width, &height, &format);
    status = otf_session_frame(&count, (otf_session *)s->ptr, pixels, width, height,
                               (size_t)width * (format == OTF_PIXEL_GRAY8 ? 1 : 2), format, exposure, stage);
    mxFree(pixels);
    check(status, a->command, s);
    out[0] = mxCreateDoubleScalar((double)count);
}

/* count = session_detections(session, spheres, width, height, exposure_time_s[, stage_um]):
 * spheres N-by-4, rows [x_px y_px radius_px kind] in camera pixels. */
static void cmd_session_detections(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SESSION);
    const int32_t width = (int32_t)arg_integer(a, 2, "width", 1, 65536);
    const int32_t height = (int32_t)arg_integer(a, 3, "height", 1, 65536);
    const double exposure = arg_double(a, 4, "exposure_time_s");
    double stage[3];
    otf_sphere *spheres;
    size_t n, count = 0;
    int status;
    arg_stage(a, 5, stage);
    spheres = arg_spheres(a, 1, &n);
    status = otf_session_detections(&count, (otf_session *)s->ptr, spheres, n, sizeof *spheres, width, height,
                                    exposure, stage);
    mxFree(spheres);
    check(status, a->command, s);
    out[0] = mxCreateDoubleScalar((double)count);
}

/* session_set_binding(session, anchor_id, angles_deg[, site[, trapped_id]]) and
 * session_set_goal(session, goal_um[, trapped_id]) */
static void cmd_session_task(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SESSION);
    (void)out;
    if (strcmp(a->command, "session_set_goal") == 0) {
        double goal[3];
        arg_vec3(a, 1, "goal_um", goal);
        check(otf_session_set_goal((otf_session *)s->ptr,
                                   a->nrhs > 2 ? (int32_t)arg_integer(a, 2, "trapped_id", 0, 2147483647.0) : 0, goal),
              a->command, s);
    } else {
        const mxArray *angles = arg(a, 2);
        if (!is_real_double(angles) || mxGetNumberOfElements(angles) == 0)
            fail_arg(a->command, "angles_deg must be a non-empty real double vector");
        check(otf_session_set_binding((otf_session *)s->ptr,
                                      a->nrhs > 4 ? (int32_t)arg_integer(a, 4, "trapped_id", 0, 2147483647.0) : 0,
                                      (int32_t)arg_integer(a, 1, "anchor_id", 1, 2147483647.0), mxGetPr(angles),
                                      mxGetNumberOfElements(angles),
                                      a->nrhs > 3 ? (size_t)arg_integer(a, 3, "site", 0, 359) : 0),
              a->command, s);
    }
}

/* session_engage, session_disengage, session_finish(session, reason) */
static void cmd_session_control(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SESSION);
    otf_session *session = (otf_session *)s->ptr;
    (void)out;
    if (strcmp(a->command, "session_engage") == 0) check(otf_session_engage(session), a->command, s);
    else if (strcmp(a->command, "session_disengage") == 0) check(otf_session_disengage(session), a->command, s);
    else check(otf_session_finish(session, (int32_t)arg_integer(a, 1, "reason", 0, 100)), a->command, s);
}

/* session_set_feedback(session, mode, gain_N_per_pN); session_bead_offset(session,
 * offset_um, time_s): the measured trap force (session.h). */
static void cmd_session_feedback(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SESSION);
    otf_session *session = (otf_session *)s->ptr;
    (void)out;
    if (strcmp(a->command, "session_set_feedback") == 0) {
        check(otf_session_set_feedback(session, (int32_t)arg_integer(a, 1, "mode", -2147483648.0, 2147483647.0),
                                       arg_double(a, 2, "gain_N_per_pN")),
              a->command, s);
    } else {
        double offset[3];
        arg_vec3(a, 1, "offset_um", offset);
        check(otf_session_bead_offset(session, offset, arg_double(a, 2, "time_s")), a->command, s);
    }
}

/* out = session_tick(session, in): in has any field of otf_session_input (0 when absent). */
static void cmd_session_tick(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SESSION);
    otf_session_input in;
    otf_session_output o;
    memset(&in, 0, sizeof in);
    in.struct_size = sizeof in;
    arg_options(a, 1, session_input_fields, &in);
    memset(&o, 0, sizeof o);
    o.struct_size = sizeof o;
    check(otf_session_tick(&o, (otf_session *)s->ptr, &in), a->command, s);
    out[0] = options_out(session_output_fields, &o);
}

/* events = session_events(session): a struct array, oldest first. */
static void cmd_session_events(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SESSION);
    otf_session_event events[256];
    size_t n = 0, k;
    int f;
    check(otf_session_events(events, 256, &n, (otf_session *)s->ptr, sizeof events[0]), a->command, s);
    {
        const char *names[6];
        for (f = 0; f < 6; ++f) names[f] = session_event_fields[f].name;
        out[0] = mxCreateStructMatrix(1, n, 6, names);
    }
    for (k = 0; k < n; ++k) {
        mxArray *one = options_out(session_event_fields, &events[k]);
        for (f = 0; f < 6; ++f) mxSetFieldByNumber(out[0], k, f, mxDuplicateArray(mxGetFieldByNumber(one, 0, f)));
        mxDestroyArray(one);
    }
}

/* [summary, text] = session_summary(session) */
static void cmd_session_summary(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SESSION);
    otf_session_summary m;
    char text[512];
    memset(&m, 0, sizeof m);
    m.struct_size = sizeof m;
    check(otf_session_get_summary(&m, (otf_session *)s->ptr), a->command, s);
    out[0] = options_out(session_summary_fields, &m);
    if (otf_session_outcome_copy(text, sizeof text, (otf_session *)s->ptr) < 0) text[0] = '\0';
    out[1] = mxCreateString(text);
}

/* session_set_device_message(session, device, message) */
static void cmd_session_device_message(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SESSION);
    char message[256];
    (void)out;
    if (!mxIsChar(arg(a, 2)) || mxGetString(arg(a, 2), message, sizeof message) != 0)
        fail_arg(a->command, "message must be a character vector of at most 255 characters");
    check(otf_session_set_device_message((otf_session *)s->ptr, (int32_t)arg_integer(a, 1, "device", 0, 64),
                                         message),
          a->command, s);
}

/* spheres = session_spheres(session): a struct array of id, role, position_um, radius_um,
 * flags. */
static void cmd_session_spheres(const args_t *a, mxArray *out[]) {
    static const char *names[] = {"id", "role", "position_um", "radius_um", "flags"};
    slot_t *s = SLOT(0, KIND_SESSION);
    int32_t ids[1024], roles[1024], flags[1024];
    double xyz[3 * 1024], radius[1024];
    size_t n = 0, k;
    check(otf_session_spheres(ids, roles, xyz, radius, flags, 1024, &n, (otf_session *)s->ptr), a->command, s);
    out[0] = mxCreateStructMatrix(1, n, 5, names);
    for (k = 0; k < n; ++k) {
        mxSetFieldByNumber(out[0], k, 0, mxCreateDoubleScalar(ids[k]));
        mxSetFieldByNumber(out[0], k, 1, mxCreateDoubleScalar(roles[k]));
        mxSetFieldByNumber(out[0], k, 2, row3(xyz + 3 * k));
        mxSetFieldByNumber(out[0], k, 3, mxCreateDoubleScalar(radius[k]));
        mxSetFieldByNumber(out[0], k, 4, mxCreateDoubleScalar(flags[k]));
    }
}

/* scene = session_scene(session): a scene handle of its own, freed with scene_free. */
static void cmd_session_scene(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SESSION);
    otf_scene *scene = NULL;
    check(otf_session_scene(&scene, (otf_session *)s->ptr), a->command, s);
    out[0] = new_handle(KIND_SCENE, scene);
}

/* stage_um = session_stage_at(session, time_s) */
static void cmd_session_stage_at(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_SESSION);
    double stage[3];
    check(otf_session_stage_at(stage, (otf_session *)s->ptr, arg_double(a, 1, "time_s")), a->command, s);
    out[0] = row3(stage);
}

/* --- the position detector (otforce/detector.h): any URI, so a new backend needs no
 * change here ---------------------------------------------------------------------------- */

static const field_t detector_fields[] = {FIELD(otf_detector_options, timeout_s, F_DOUBLE), {NULL, 0, F_DOUBLE}};

static const field_t detector_sample_fields[] = {
    FIELD(otf_detector_sample, channel_count, F_INT32), FIELD(otf_detector_sample, time_s, F_DOUBLE),
    FIELD(otf_detector_sample, index, F_UINT64),        FIELD(otf_detector_sample, skipped, F_UINT64),
    FIELD(otf_detector_sample, saturated, F_UINT32),    {NULL, 0, F_DOUBLE}};

/* det = detector_open(uri[, options]) */
static void cmd_detector_open(const args_t *a, mxArray *out[]) {
    otf_detector_options o;
    otf_detector *d = NULL;
    char *uri;
    if (!mxIsChar(arg(a, 0)) || mxGetM(arg(a, 0)) > 1)
        fail_arg(a->command, "uri must be a character vector");
    check(otf_detector_options_init(&o, sizeof o), a->command, NULL);
    arg_options(a, 1, detector_fields, &o);
    uri = mxArrayToString(arg(a, 0)); /* mxMalloc'd: freed by MATLAB if an error follows */
    if (uri == NULL) fail_arg(a->command, "uri must be a character vector");
    check(otf_detector_open(&d, uri, &o), a->command, NULL);
    mxFree(uri);
    out[0] = new_handle(KIND_DETECTOR, d);
}

/* A text the library copies snprintf-style (a channel name, the device info). */
static mxArray *copied_text(int length, const char *command, const slot_t *s, int (*copy)(char *, size_t, const otf_detector *, int32_t), int32_t channel) {
    char *buf;
    mxArray *m;
    if (length < 0) check(length, command, s);
    buf = (char *)mxMalloc((size_t)length + 1);
    copy(buf, (size_t)length + 1, (const otf_detector *)s->ptr, channel);
    m = mxCreateString(buf);
    mxFree(buf);
    return m;
}

static int name_copy(char *b, size_t n, const otf_detector *d, int32_t c) { return otf_detector_channel_name_copy(b, n, d, c); }
static int info_copy(char *b, size_t n, const otf_detector *d, int32_t c) { (void)c; return otf_detector_device_info_copy(b, n, d); }

/* info = detector_info(det): channels (a cell row of names), range_V (channels-by-2: min,
 * max), device_info (the device's own "key=value" lines) and fault (0 or the status). */
static void cmd_detector_info(const args_t *a, mxArray *out[]) {
    static const char *names[] = {"channels", "range_V", "device_info", "fault"};
    slot_t *s = SLOT(0, KIND_DETECTOR);
    const otf_detector *d = (const otf_detector *)s->ptr;
    int32_t count = 0, c, fault = 0;
    mxArray *channels, *range;
    check(otf_detector_channel_count(&count, d), a->command, s);
    check(otf_detector_fault(&fault, d), a->command, s);
    channels = mxCreateCellMatrix(1, (size_t)count);
    range = mxCreateDoubleMatrix((size_t)count, 2, mxREAL);
    for (c = 0; c < count; ++c) {
        double lo = 0, hi = 0;
        mxSetCell(channels, (size_t)c, copied_text(otf_detector_channel_name_copy(NULL, 0, d, c), a->command, s, name_copy, c));
        check(otf_detector_channel_range(&lo, &hi, d, c), a->command, s);
        mxGetPr(range)[c] = lo;
        mxGetPr(range)[count + c] = hi;
    }
    out[0] = mxCreateStructMatrix(1, 1, 4, names);
    mxSetFieldByNumber(out[0], 0, 0, channels);
    mxSetFieldByNumber(out[0], 0, 1, range);
    mxSetFieldByNumber(out[0], 0, 2, copied_text(otf_detector_device_info_copy(NULL, 0, d), a->command, s, info_copy, 0));
    mxSetFieldByNumber(out[0], 0, 3, mxCreateDoubleScalar(fault));
}

/* [volts, sample] = detector_read(det): the newest sample, a row of volts per channel, and
 * channel_count, time_s, index, skipped, saturated. */
static void cmd_detector_read(const args_t *a, mxArray *out[]) {
    slot_t *s = SLOT(0, KIND_DETECTOR);
    double volts[OTF_DETECTOR_MAX_CHANNELS];
    otf_detector_sample info;
    info.struct_size = sizeof info;
    check(otf_detector_read(volts, OTF_DETECTOR_MAX_CHANNELS, &info, (otf_detector *)s->ptr), a->command, s);
    out[0] = mxCreateDoubleMatrix(1, (size_t)info.channel_count, mxREAL);
    memcpy(mxGetPr(out[0]), volts, (size_t)info.channel_count * sizeof(double));
    out[1] = options_out(detector_sample_fields, &info);
}

/* A real double vector of 1 to OTF_DETECTOR_MAX_CHANNELS values (or empty, if allowed). */
static size_t arg_channels(const args_t *a, int i, const char *name, double out[OTF_DETECTOR_MAX_CHANNELS], int empty_ok) {
    char what[160];
    const mxArray *m = arg(a, i);
    const size_t n = mxGetNumberOfElements(m);
    if (!is_real_double(m) || (n == 0 && !empty_ok) || n > OTF_DETECTOR_MAX_CHANNELS ||
        mxGetNumberOfDimensions(m) != 2 || (n > 0 && mxGetM(m) != 1 && mxGetN(m) != 1)) {
        snprintf(what, sizeof what, "%s must be a real double vector of %s1 to %d values", name,
                 empty_ok ? "0 or " : "", (int)OTF_DETECTOR_MAX_CHANNELS);
        fail_arg(a->command, what);
    }
    if (n > 0) memcpy(out, mxGetPr(m), n * sizeof(double));
    return n;
}

/* offset_um = detector_offset_um(volts, zero_V, rd_um_per_V): Rd (V - V0) per channel;
 * zero_V may be [] (zero volts at the trap centre). */
static void cmd_detector_offset_um(const args_t *a, mxArray *out[]) {
    double volts[OTF_DETECTOR_MAX_CHANNELS], zero[OTF_DETECTOR_MAX_CHANNELS], rd[OTF_DETECTOR_MAX_CHANNELS];
    double offset[OTF_DETECTOR_MAX_CHANNELS];
    const size_t n = arg_channels(a, 0, "volts", volts, 0);
    const size_t nz = arg_channels(a, 1, "zero_V", zero, 1);
    const size_t nr = arg_channels(a, 2, "rd_um_per_V", rd, 0);
    if ((nz != 0 && nz != n) || nr != n) fail_arg(a->command, "volts, zero_V and rd_um_per_V must have one value per channel");
    check(otf_detector_offset_um(offset, OTF_DETECTOR_MAX_CHANNELS, volts, nz ? zero : NULL, rd, n), a->command, NULL);
    out[0] = mxCreateDoubleMatrix(1, n, mxREAL);
    memcpy(mxGetPr(out[0]), offset, n * sizeof(double));
}

/* name, handler, fewest and most inputs after the command, outputs */
static const struct command {
    const char *name;
    handler fn;
    int min_in, max_in, outs;
} commands[] = {
    {"version", cmd_version, 0, 0, 1},
    {"vision_detect", cmd_vision_detect, 1, 2, 1},
    {"vision_render", cmd_vision_render, 3, 4, 1},
    {"strerror", cmd_strerror, 1, 1, 1},
    {"constants", cmd_constants, 0, 0, 1},
    {"physics_water_viscosity", cmd_physics, 1, 1, 1},
    {"physics_stokes_drag", cmd_physics, 2, 2, 1},
    {"physics_wall_factor", cmd_physics, 3, 3, 1},
    {"physics_escape_force", cmd_physics, 3, 3, 1},
    {"physics_max_safe_speed", cmd_physics, 3, 3, 1},
    {"frames_new", cmd_frames_new, 0, 1, 1},
    {"frames_free", cmd_free, 1, 1, 0},
    {"frames_get_options", cmd_frames_get_options, 1, 1, 1},
    {"frames_scale", cmd_frames_scale, 3, 3, 1},
    {"frames_convert", cmd_frames_convert, 4, 4, 1},
    {"frames_display_force", cmd_frames_force, 2, 2, 1},
    {"frames_particle_force", cmd_frames_force, 2, 2, 1},
    {"scene_new", cmd_scene_new, 0, 1, 1},
    {"scene_free", cmd_free, 1, 1, 0},
    {"scene_add_sphere", cmd_scene_edit, 5, 5, 0},
    {"scene_add_capsule", cmd_scene_edit, 5, 5, 0},
    {"scene_add_box", cmd_scene_edit, 4, 4, 0},
    {"scene_move", cmd_scene_edit, 3, 3, 0},
    {"scene_remove", cmd_scene_edit, 2, 2, 0},
    {"scene_set_trapped", cmd_scene_edit, 2, 2, 0},
    {"scene_set_goal", cmd_scene_edit, 2, 2, 0},
    {"scene_set_pattern", cmd_scene_edit, 3, 3, 0},
    {"scene_select_site", cmd_scene_edit, 2, 2, 0},
    {"scene_commit", cmd_scene_edit, 1, 1, 0},
    {"scene_binding_sites", cmd_scene_binding_sites, 1, 1, 1},
    {"scene_contacts", cmd_scene_contacts, 3, 3, 3},
    {"guidance_new", cmd_guidance_new, 2, 3, 1},
    {"guidance_free", cmd_free, 1, 1, 0},
    {"guidance_get_options", cmd_guidance_get_options, 1, 1, 1},
    {"guidance_engage", cmd_guidance_clutch, 2, 2, 0},
    {"guidance_disengage", cmd_guidance_clutch, 1, 1, 0},
    {"guidance_evaluate", cmd_guidance_evaluate, 4, 4, 1},
    {"guidance_field", cmd_guidance_field, 2, 2, 2},
    {"guidance_damping", cmd_guidance_damping, 1, 1, 1},
    {"governor_new", cmd_governor_new, 1, 2, 1},
    {"governor_free", cmd_free, 1, 1, 0},
    {"governor_step", cmd_governor_step, 3, 3, 2},
    {"governor_reset", cmd_governor_position, 2, 2, 0},
    {"governor_position", cmd_governor_position, 1, 1, 1},
    {"plan_path", cmd_plan_path, 2, 3, 1},
    {"trap_new", cmd_trap_new, 0, 1, 1},
    {"trap_free", cmd_free, 1, 1, 0},
    {"trap_get_options", cmd_trap_get_options, 1, 1, 1},
    {"trap_restoring_force", cmd_trap_per_point, 2, 2, 1},
    {"trap_drag", cmd_trap_per_point, 2, 2, 1},
    {"trap_seed", cmd_trap_seed, 2, 2, 0},
    {"trap_step", cmd_trap_step, 4, 4, 1},
    {"trap_escaped", cmd_trap_escaped, 2, 2, 1},
    {"learning_fit_curve", cmd_learning_fit_curve, 2, 3, 1},
    {"escape_options", cmd_escape_options, 0, 1, 1},
    {"escape_calibrate", cmd_escape_calibrate, 5, 6, 2},
    {"escape_trap_options", cmd_escape_trap_options, 1, 3, 1},
    {"height_fit_escapes", cmd_height_fit_escapes, 3, 3, 2},
    {"psd_options", cmd_psd_options, 0, 1, 1},
    {"psd_calibrate", cmd_psd, 2, 3, 1},
    {"psd_spectrum", cmd_psd, 2, 3, 3},
    {"metrics_trial", cmd_metrics_trial, 3, 3, 1},
    {"teleop_new", cmd_teleop_new, 3, 4, 1},
    {"teleop_free", cmd_free, 1, 1, 0},
    {"teleop_engage", cmd_teleop_engage, 3, 3, 0},
    {"teleop_disengage", cmd_teleop_engage, 1, 1, 0},
    {"teleop_tick", cmd_teleop_tick, 2, 2, 1},
    {"session_new", cmd_session_new, 2, 3, 1},
    {"session_free", cmd_free, 1, 1, 0},
    {"session_frame", cmd_session_frame, 3, 4, 1},
    {"session_detections", cmd_session_detections, 5, 6, 1},
    {"session_set_binding", cmd_session_task, 3, 5, 0},
    {"session_set_goal", cmd_session_task, 2, 3, 0},
    {"session_engage", cmd_session_control, 1, 1, 0},
    {"session_set_feedback", cmd_session_feedback, 3, 3, 0},
    {"session_bead_offset", cmd_session_feedback, 3, 3, 0},
    {"session_disengage", cmd_session_control, 1, 1, 0},
    {"session_finish", cmd_session_control, 2, 2, 0},
    {"session_tick", cmd_session_tick, 2, 2, 1},
    {"session_events", cmd_session_events, 1, 1, 1},
    {"session_summary", cmd_session_summary, 1, 1, 2},
    {"session_set_device_message", cmd_session_device_message, 3, 3, 0},
    {"session_spheres", cmd_session_spheres, 1, 1, 1},
    {"session_scene", cmd_session_scene, 1, 1, 1},
    {"session_stage_at", cmd_session_stage_at, 2, 2, 1},
    {"detector_open", cmd_detector_open, 1, 2, 1},
    {"detector_free", cmd_free, 1, 1, 0},
    {"detector_info", cmd_detector_info, 1, 1, 1},
    {"detector_read", cmd_detector_read, 1, 1, 2},
    {"detector_offset_um", cmd_detector_offset_um, 3, 3, 1},
};

void mexFunction(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    char name[64];
    size_t k;
    args_t a;
    mxArray *out[4] = {NULL, NULL, NULL, NULL};
    int i;
    if (!at_exit_registered) {
        mexAtExit(free_all);
        start_generations();
        at_exit_registered = 1;
    }
    if (nrhs < 1 || !mxIsChar(prhs[0]) || mxGetString(prhs[0], name, sizeof name) != 0)
        mexErrMsgIdAndTxt("otforce:bad_command", "otforce_mex: the first argument must be a command name");
    for (k = 0; k < sizeof commands / sizeof commands[0] && strcmp(commands[k].name, name) != 0; ++k) {}
    if (k == sizeof commands / sizeof commands[0])
        mexErrMsgIdAndTxt("otforce:bad_command", "otforce_mex: unknown command '%s'", name);
    a.command = commands[k].name;
    a.nrhs = nrhs - 1;
    a.prhs = prhs + 1;
    if (a.nrhs < commands[k].min_in || a.nrhs > commands[k].max_in)
        mexErrMsgIdAndTxt("otforce:bad_argument", "otforce_mex('%s'): takes %d to %d arguments, not %d",
                          a.command, commands[k].min_in, commands[k].max_in, a.nrhs);
    if (nlhs > commands[k].outs && !(nlhs == 1 && commands[k].outs == 0))
        mexErrMsgIdAndTxt("otforce:bad_argument", "otforce_mex('%s'): gives %d outputs, not %d",
                          a.command, commands[k].outs, nlhs);
    commands[k].fn(&a, out);
    for (i = 0; i < commands[k].outs; ++i) {
        if (i < nlhs || (i == 0 && nlhs == 0)) plhs[i] = out[i];
        else if (out[i] != NULL) mxDestroyArray(out[i]);
    }
}
