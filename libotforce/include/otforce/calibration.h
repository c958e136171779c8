/*
 * otforce/calibration.h - trap calibration (physics.md section 6; paper section 5):
 * escape ramps, the height fit, and equipartition plus power-spectrum calibration.
 *
 * Units: lengths in um, speeds in um/s, forces in pN, stiffness in pN/um, drag in
 * pN s/um, diffusion in um^2/s, frequency in Hz, time in s.
 *
 * Every fit minimises through NLopt. A result struct carries "converged": 1 means NLopt
 * stopped on its tolerance at an interior minimum with a positive-definite curvature;
 * 0 means the numbers are the best estimate found and must not be used as a calibration.
 * Result structs are filled by the call; the caller sets struct_size = sizeof the struct
 * (fields are only ever appended, common.h).
 *
 * Thread safety: every function here is pure and may be called from any thread.
 */
#ifndef OTFORCE_CALIBRATION_H
#define OTFORCE_CALIBRATION_H

#include "otforce/common.h"
#include "otforce/trap.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- escape ramps (escape-force method, Visscher, Gross and Block 1996) ---------------- */

/* The distribution of escape speeds over repeated ramps. */
typedef enum otf_escape_distribution {
    OTF_ESCAPE_NORMAL = 0,  /* P(escape by v) = Phi((v - median) / sigma) */
    OTF_ESCAPE_LOGISTIC = 1 /* P(escape by v) = 1 / (1 + exp(-(v - median) / s)) */
} otf_escape_distribution;

/* Append-only; see common.h. Defaults are the paper's rig (physics.md sections 2, 4, 6). */
typedef struct otf_escape_options {
    uint32_t struct_size;
    double radius_um;                 /* 1.75 */
    double temperature_c;             /* 20 */
    double working_height_um;         /* centre height where the rig works; 1.925 (h/r 1.1) */
    double ramp_height_um;            /* centre height of the ramps; 0 = bulk (the method) */
    double threshold_um;              /* escape when |offset| passes this; 0 = radius_um */
    double linear_fraction;           /* drag fit uses speeds <= this x the ramp's escape; 0.2 */
    int32_t distribution;             /* otf_escape_distribution; OTF_ESCAPE_NORMAL */
    double confidence;                /* of the intervals; 0.95 */
    double safety_margin;             /* v_max is reduced by this fraction; 0 */
    double governor_escape_probability; /* governor speed: P(escape) there; 0.01 */
    double display_force_cap_N;       /* physics.md section 2: 2 N */
    double stylus_mm_per_sample_um;   /* physics.md section 2: 1000/600 = 1.6667 mm per um */
    double max_stable_damping_Ns_per_mm; /* physics.md section 4: Phantom Omni, 0.005 */
} otf_escape_options;

OTF_API int otf_escape_options_init(otf_escape_options *opts, uint32_t struct_size);

typedef struct otf_escape_result {
    uint32_t struct_size;
    int32_t converged;
    int32_t ramp_count;
    int32_t escaped_count;             /* ramps that escaped; the others are right-censored */
    int32_t drag_point_count;          /* samples in the drag-method fit */
    double escape_velocity_um_s;       /* median of the fitted distribution, at ramp height */
    double escape_velocity_err_um_s;   /* its standard error */
    double escape_velocity_low_um_s;   /* confidence interval of the median */
    double escape_velocity_high_um_s;
    double escape_velocity_spread_um_s; /* standard deviation of the distribution */
    double escape_velocity_spread_err_um_s;
    double escape_velocity_spread_low_um_s;
    double escape_velocity_spread_high_um_s;
    double drag_pN_s_per_um;           /* gamma at ramp height */
    double escape_force_pN;            /* gamma * median */
    double escape_force_err_pN;
    double stiffness_pN_per_um;        /* drag method, kappa = gamma v / x */
    double stiffness_err_pN_per_um;
    double bulk_escape_velocity_um_s;  /* the median referred to bulk fluid */
    double faxen_factor;               /* Faxen's factor at working_height_um */
    double max_velocity_um_s;          /* bulk median / faxen_factor * (1 - safety_margin) */
    double governor_velocity_um_s;     /* speed at working height with P(escape) as set */
    double haptic_damping_Ns_per_mm;   /* physics.md section 4: min(force cap / stylus speed
                                          limit, stable) */
} otf_escape_result;

/* Calibrates from count samples of one or more ramps. Sample i belongs to ramp ramp[i]
 * (samples of a ramp need not be contiguous; they are ordered by t_s), and records the
 * stage speed stage_velocity_um_s[i] (its magnitude is used) and the bead offset from the
 * trap centre (offset_x_um[i], offset_y_um[i]); a NaN offset marks a lost bead.
 *
 * Per ramp, the escape is the first sample whose offset passes threshold_um or is lost;
 * the escape speed lies between the previous sample's speed and that sample's (interval
 * censoring); a ramp that never escapes is right-censored at its top speed. The
 * distribution is fitted to all ramps by maximum likelihood; errors come from the Fisher
 * information, intervals are Wald intervals at the set confidence.
 *
 * The stiffness comes from the drag method: over the samples before escape with speed at
 * most linear_fraction of that ramp's escape speed, the offset along the ramp is a linear
 * function of the speed with slope gamma/kappa (physics.md section 6).
 *
 * out_ramp_escape_um_s (may be NULL when out_capacity is 0) receives each ramp's escape
 * speed, in ascending ramp id, or 0 for a ramp that did not escape.
 * At least 3 escaped ramps and 3 drag points are needed (OTF_E_DOMAIN). */
OTF_API int otf_escape_calibrate(otf_escape_result *out, double *out_ramp_escape_um_s,
                                 size_t out_capacity, const otf_escape_options *opts,
                                 const int32_t *ramp, const double *t_s,
                                 const double *stage_velocity_um_s, const double *offset_x_um,
                                 const double *offset_y_um, size_t count);

/* Trap options from an escape calibration: the radius, temperature and working height
 * of opts_escape, the drag-method stiffness on x and y, and the fitted escape force.
 * Fields of *trap_opts that the calibration does not measure (stiffness_z) are kept; fill
 * it with otf_trap_options_init first. */
OTF_API int otf_escape_trap_options(otf_trap_options *trap_opts,
                                    const otf_escape_result *result,
                                    const otf_escape_options *opts_escape);

/* ---- height fit --------------------------------------------------------------------- */

typedef struct otf_height_fit {
    uint32_t struct_size;
    int32_t converged;
    double bulk_escape_velocity_um_s;
    double bulk_escape_velocity_err_um_s;
    double height_offset_um;           /* true centre height = nominal + offset */
    double height_offset_err_um;
    double rms_residual_um_s;
} otf_height_fit;

/* Escape speeds measured at count >= 3 nominal centre heights fall with the wall as
 * v(h) = v_bulk / faxen(r, h_nominal + offset) (physics.md section 6). Fits v_bulk and the
 * unknown offset of the focus by least squares; out_residuals_um_s (measured - model, may be NULL when
 * out_capacity is 0) gets one residual per point. */
OTF_API int otf_height_fit_escapes(otf_height_fit *out, double *out_residuals_um_s,
                                   size_t out_capacity, double radius_um,
                                   const double *nominal_height_um,
                                   const double *escape_velocity_um_s, size_t count);

/* ---- equipartition and power spectrum ------------------------------------------------ */

/* The detector that recorded the trace, which shapes the measured spectrum. */
typedef enum otf_psd_detector {
    /* Point samples of the position itself. With camera_exposure_s > 0 this is the camera
       model (the meaning before the enum existed). */
    OTF_PSD_DETECTOR_NONE = 0,
    /* A silicon photodiode's parasitic filter (Berg-Sorensen et al. 2003):
       |H(f)|^2 = alpha^2 + (1 - alpha^2) / (1 + (f / f_diode)^2), fitted unless fixed. */
    OTF_PSD_DETECTOR_DIODE = 1,
    /* A camera: exposure averaging over camera_exposure_s (> 0 required). */
    OTF_PSD_DETECTOR_CAMERA = 2
} otf_psd_detector;

/* The unit of the trace: positions in um or nm, or a detector's volts. */
typedef enum otf_psd_units {
    OTF_PSD_UNITS_UM = 0,
    OTF_PSD_UNITS_NM = 1,
    OTF_PSD_UNITS_VOLTS = 2
} otf_psd_units;

/* Bits of otf_psd_result.quality. The first three make the fit "not a calibration"
 * (is_calibration = 0); the last two are warnings about a number that is still usable. */
typedef enum otf_psd_quality {
    OTF_PSD_CORNER_OUTSIDE_BAND = 1,   /* f_c is not inside the fitted band */
    OTF_PSD_CORNER_UNDETERMINED = 2,   /* f_c's standard error exceeds half of f_c */
    OTF_PSD_MODEL_MISFIT = 4,          /* chi2_per_dof > 3: the model does not describe
                                          the spectrum */
    OTF_PSD_DIFFUSION_IMPLAUSIBLE = 8, /* um/nm: D outside [1/2, 2] x Einstein */
    OTF_PSD_LOW_BACKING = 16,          /* warning: backing_percent < 1 */
    OTF_PSD_DIFFUSION_OFF = 32         /* warning, um/nm: D more than 20 % from Einstein */
} otf_psd_quality;

/* Append-only; see common.h. */
typedef struct otf_psd_options {
    uint32_t struct_size;
    double radius_um;          /* 1.75 */
    double temperature_c;      /* 20 */
    double height_um;          /* centre height for Faxen's correction of gamma; 0 = bulk */
    double camera_exposure_s;  /* 0 = point-sampled; else the camera's exposure time */
    double fit_min_hz;         /* 0 = the first non-zero frequency */
    double fit_max_hz;         /* 0 = just below Nyquist */
    size_t block_length;       /* samples per averaged block; 0 = auto: the longest power
                                  of two up to 65536 that leaves >= 32 blocks */
    int32_t hydrodynamic;      /* 1: frequency-dependent drag and bead inertia (below); 0 */
    double bead_density_kg_m3; /* for the inertia; 1050 (polystyrene) */
    double fluid_density_kg_m3; /* for the drag's frequency dependence; 998.2 (water, 20 C) */
    int32_t detector;          /* otf_psd_detector; OTF_PSD_DETECTOR_NONE */
    double diode_frequency_hz; /* DIODE: f_diode fixed at this value; 0 = fitted */
    double diode_alpha;        /* DIODE: alpha fixed at this value in [0, 1] when
                                  diode_alpha_fixed is 1 */
    int32_t diode_alpha_fixed; /* 0 = alpha fitted */
    int32_t units;             /* otf_psd_units of the trace; OTF_PSD_UNITS_UM */
    double viscosity_pa_s;     /* 0 = water at temperature_c (Huber et al. 2009) */
    int32_t noise_floor;       /* 1: the model adds a fitted white floor (a camera's
                                  localisation noise, a detector's electronics); 0 */
} otf_psd_options;

OTF_API int otf_psd_options_init(otf_psd_options *opts, uint32_t struct_size);

typedef struct otf_psd_result {
    uint32_t struct_size;
    int32_t converged;
    int32_t block_count;
    int32_t fit_point_count;           /* averaged spectral points in the fit */
    int32_t block_length;              /* samples per block actually used */
    double corner_frequency_hz;
    double corner_frequency_err_hz;
    double diffusion_um2_per_s;        /* fitted (um, nm); volts: Rd^2 x diffusion_V2_per_s */
    double diffusion_err_um2_per_s;
    double diffusion_expected_um2_per_s; /* Einstein, k_B T / gamma */
    double drag_pN_s_per_um;           /* gamma, wall-corrected when height_um > 0; for an
                                          active calibration the measured k_B T / D */
    double stiffness_pN_per_um;        /* 2 pi gamma f_c */
    double stiffness_err_pN_per_um;
    double equipartition_stiffness_pN_per_um; /* k_B T / var(x), var(x) without the fitted
                                          noise floor and restored through a diode's
                                          filter or a camera's exposure by the model */
    double equipartition_stiffness_err_pN_per_um;
    /* Appended with the detector models, the units and the fit quality. */
    int32_t is_calibration;            /* converged and no gate of otf_psd_quality failed */
    int32_t quality;                   /* otf_psd_quality bits */
    int32_t detector;                  /* the otf_psd_detector model used */
    int32_t units;                     /* the otf_psd_units of the trace */
    double chi2_per_dof;               /* M sum (P_obs / P_model - 1)^2 / (points - params) */
    double backing_percent;            /* P(chi2 >= this) under the model, in percent */
    double fit_min_hz;                 /* the lowest and highest frequency fitted */
    double fit_max_hz;
    double diode_frequency_hz;         /* DIODE: fitted or fixed f_diode; else 0 */
    double diode_frequency_err_hz;     /* 0 when fixed */
    double diode_alpha;
    double diode_alpha_err;
    double viscosity_pa_s;             /* the viscosity used for gamma */
    double diffusion_V2_per_s;         /* volts: the fitted D; else 0 */
    double diffusion_err_V2_per_s;
    double displacement_sensitivity_um_per_V; /* volts: Rd; else 0 */
    double displacement_sensitivity_err_um_per_V;
    double force_sensitivity_pN_per_V; /* volts: Rf = Rd kappa; else 0 */
    double force_sensitivity_err_pN_per_V;
    int32_t active;                    /* 1 for otf_psd_calibrate_active */
    double drive_frequency_hz;         /* active: the stage's drive */
    double drive_amplitude_um;
    double drive_power;                /* active: W_ex, the spike's power above the thermal
                                          spectrum, in the trace's unit^2 */
    double drive_power_expected_um2;   /* active: W_th = A^2 / (2 (1 + f_c^2 / f_d^2)) */
    /* Appended with the noise floor: with noise_floor 1, the fitted white floor as a
     * two-sided density in um^2/Hz (V^2/Hz for volts; a white noise of variance s^2 sampled
     * at f_s has s^2 / f_s), and its standard error; else 0. A trace without a floor gives
     * a value within its error of 0, of either sign. */
    double noise_floor_per_hz;
    double noise_floor_err_per_hz;
} otf_psd_result;

/* Calibrates from count samples x_um (in opts->units) at sample_rate_hz. The trace is cut
 * into blocks, their periodograms averaged, and the exact spectrum of a sampled (and, for
 * camera data, exposure-averaged) Ornstein-Uhlenbeck process - which contains aliasing -
 * fitted by maximum likelihood (gamma-distributed averages; Berg-Sorensen and Flyvbjerg
 * 2004). The exposure must not exceed the frame interval. count must give at least 4
 * blocks of 64 samples or more.
 *
 * With OTF_PSD_DETECTOR_DIODE the photodiode's filter is part of the model: the diode
 * passes a fraction alpha at once and the rest through a first-order low-pass at f_diode
 * (Berg-Sorensen, Oddershede, Florin and Flyvbjerg 2003), which gives exactly
 * |H(f)|^2 = alpha^2 + (1 - alpha^2) / (1 + (f / f_diode)^2); the filtered, point-sampled
 * spectrum is aliased exactly (physics.md section 6). f_diode and alpha are fitted unless
 * fixed.
 *
 * Fit quality is always reported: chi2_per_dof and backing_percent (the chi-squared of
 * pylake, M sum (P_obs / P_model - 1)^2 over the fitted points, and its upper-tail
 * probability). quality and is_calibration say whether the result is a calibration.
 *
 * In volts (OTF_PSD_UNITS_VOLTS) the fit gives D in V^2/s, and with the Einstein D of the
 * bead the displacement sensitivity Rd = sqrt(D_Einstein / D_V), stiffness 2 pi gamma f_c
 * and force sensitivity Rf = Rd kappa.
 *
 * With hydrodynamic = 1 the model is instead the hydrodynamically correct spectrum of a
 * sphere in bulk fluid (Berg-Sorensen and Flyvbjerg 2004, eq. 28): the drag grows with
 * frequency as sqrt(f / f_nu), f_nu = eta / (pi rho_fluid r^2), and the bead and its
 * entrained fluid have inertia, f_m = gamma0 / (2 pi m*), m* = m_bead + m_fluid/2,
 * aliased by summing the images f + n fs, each through the diode filter if one is
 * modelled. It matters for large beads at high frequency (f_nu is 104 kHz for
 * r = 1.75 um). It is modelled for point-sampled data in bulk only: with a camera or
 * height_um set it is OTF_E_DOMAIN, as is a fit over more than 32768 spectral points (its
 * per-point tables would pass 50 MB). */
OTF_API int otf_psd_calibrate(otf_psd_result *out, const otf_psd_options *opts,
                              const double *x_um, size_t count, double sample_rate_hz);

/* The averaged spectrum the fit sees, for plots: *out_count frequencies (Hz) from the
 * first non-zero one to just below Nyquist, the measured power (unit^2/Hz, two-sided
 * density) and the fitted model at each. Each array holds out_capacity values. With
 * out_capacity 0 (the arrays may then be NULL) the call only sets *out_count; a non-zero
 * capacity below *out_count is OTF_E_CAPACITY. */
OTF_API int otf_psd_spectrum(double *out_frequency_hz, double *out_power_um2_per_hz,
                             double *out_model_um2_per_hz, size_t out_capacity,
                             size_t *out_count, const otf_psd_options *opts,
                             const double *x_um, size_t count, double sample_rate_hz);

/* Append-only; see common.h. The stage's sinusoidal drive of an active calibration. */
typedef struct otf_psd_drive {
    uint32_t struct_size;
    double frequency_hz; /* f_d; 0 = found in the stage trace */
    double amplitude_um; /* A; 0 = measured from the stage trace */
} otf_psd_drive;

OTF_API int otf_psd_drive_init(otf_psd_drive *drive, uint32_t struct_size);

/* Active calibration (Tolic-Norrelykke et al., Rev. Sci. Instrum. 77, 103101 (2006);
 * physics.md section 6): while the stage oscillates as A sin(2 pi f_d t), the detector
 * trace (opts->units, volts for a photodiode) holds a spike at f_d. The block length is
 * chosen so that f_d falls on a frequency bin; the thermal spectrum is fitted without that
 * bin, and the spike's power above it, W_ex, against the bead's expected response
 * W_th = A^2 / (2 (1 + f_c^2 / f_d^2)), gives Rd = sqrt(W_th / W_ex) (corrected for the
 * detector filter at f_d). Then D = Rd^2 D_V, gamma = k_B T / D and kappa = 2 pi gamma f_c
 * need no radius and no viscosity: those of opts only give diffusion_expected_um2_per_s.
 *
 * stage_um (count samples of the stage position along the trace's axis, or NULL) supplies
 * whatever drive leaves at 0: f_d from its strongest spectral line, A from that line's
 * power. A drive whose spike does not stand out of the thermal spectrum is OTF_E_DOMAIN. */
OTF_API int otf_psd_calibrate_active(otf_psd_result *out, const otf_psd_options *opts,
                                     const otf_psd_drive *drive, const double *signal,
                                     const double *stage_um, size_t count,
                                     double sample_rate_hz);

#ifdef __cplusplus
}
#endif

#endif /* OTFORCE_CALIBRATION_H */
