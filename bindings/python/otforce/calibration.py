"""Trap calibration (otforce/calibration.h; physics.md section 6): escape ramps, the height fit,
equipartition and the power spectrum. Every function is pure and thread-safe. A result's
converged is False when the numbers are the best estimate found and must not be used."""
from __future__ import annotations

import ctypes
from ctypes import POINTER, Structure, c_double, c_int, c_int32, c_size_t, c_uint32
from typing import Any, Optional, Tuple

import numpy as np

from . import _arrays
from ._arrays import c_double_p as _D, c_int32_p as _I
from ._library import call, declare_all, options, options_dict, result, result_tuple
from .trap import TrapOptions


class EscapeOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("radius_um", c_double),
                ("temperature_c", c_double), ("working_height_um", c_double),
                ("ramp_height_um", c_double), ("threshold_um", c_double),
                ("linear_fraction", c_double), ("distribution", c_int32),
                ("confidence", c_double), ("safety_margin", c_double),
                ("governor_escape_probability", c_double), ("display_force_cap_N", c_double),
                ("stylus_mm_per_sample_um", c_double),
                ("max_stable_damping_Ns_per_mm", c_double)]


class EscapeResultStruct(Structure):
    _fields_ = [("struct_size", c_uint32), ("converged", c_int32), ("ramp_count", c_int32),
                ("escaped_count", c_int32), ("drag_point_count", c_int32)] + [
        (f, c_double) for f in (
            "escape_velocity_um_s", "escape_velocity_err_um_s", "escape_velocity_low_um_s",
            "escape_velocity_high_um_s", "escape_velocity_spread_um_s",
            "escape_velocity_spread_err_um_s", "escape_velocity_spread_low_um_s",
            "escape_velocity_spread_high_um_s", "drag_pN_s_per_um", "escape_force_pN",
            "escape_force_err_pN", "stiffness_pN_per_um", "stiffness_err_pN_per_um",
            "bulk_escape_velocity_um_s", "faxen_factor", "max_velocity_um_s",
            "governor_velocity_um_s", "haptic_damping_Ns_per_mm")]


class HeightFitStruct(Structure):
    _fields_ = [("struct_size", c_uint32), ("converged", c_int32)] + [
        (f, c_double) for f in (
            "bulk_escape_velocity_um_s", "bulk_escape_velocity_err_um_s", "height_offset_um",
            "height_offset_err_um", "rms_residual_um_s")]


class PsdOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("radius_um", c_double),
                ("temperature_c", c_double), ("height_um", c_double),
                ("camera_exposure_s", c_double), ("fit_min_hz", c_double),
                ("fit_max_hz", c_double), ("block_length", c_size_t),
                ("hydrodynamic", c_int32), ("bead_density_kg_m3", c_double),
                ("fluid_density_kg_m3", c_double), ("detector", c_int32),
                ("diode_frequency_hz", c_double), ("diode_alpha", c_double),
                ("diode_alpha_fixed", c_int32), ("units", c_int32),
                ("viscosity_pa_s", c_double), ("noise_floor", c_int32)]


class PsdResultStruct(Structure):
    _fields_ = [("struct_size", c_uint32), ("converged", c_int32), ("block_count", c_int32),
                ("fit_point_count", c_int32), ("block_length", c_int32)] + [
        (f, c_double) for f in (
            "corner_frequency_hz", "corner_frequency_err_hz", "diffusion_um2_per_s",
            "diffusion_err_um2_per_s", "diffusion_expected_um2_per_s", "drag_pN_s_per_um",
            "stiffness_pN_per_um", "stiffness_err_pN_per_um",
            "equipartition_stiffness_pN_per_um", "equipartition_stiffness_err_pN_per_um")] + [
        ("is_calibration", c_int32), ("quality", c_int32), ("detector", c_int32),
        ("units", c_int32)] + [
        (f, c_double) for f in (
            "chi2_per_dof", "backing_percent", "fit_min_hz", "fit_max_hz", "diode_frequency_hz",
            "diode_frequency_err_hz", "diode_alpha", "diode_alpha_err", "viscosity_pa_s",
            "diffusion_V2_per_s", "diffusion_err_V2_per_s", "displacement_sensitivity_um_per_V",
            "displacement_sensitivity_err_um_per_V", "force_sensitivity_pN_per_V",
            "force_sensitivity_err_pN_per_V")] + [("active", c_int32)] + [
        (f, c_double) for f in (
            "drive_frequency_hz", "drive_amplitude_um", "drive_power", "drive_power_expected_um2",
            "noise_floor_per_hz", "noise_floor_err_per_hz")]


class PsdDrive(Structure):
    _fields_ = [("struct_size", c_uint32), ("frequency_hz", c_double), ("amplitude_um", c_double)]


declare_all([
    ("otf_escape_options_init", c_int, [POINTER(EscapeOptions), c_uint32]),
    ("otf_escape_calibrate", c_int,
     [POINTER(EscapeResultStruct), _D, c_size_t, POINTER(EscapeOptions), _I, _D, _D, _D, _D,
      c_size_t]),
    ("otf_escape_trap_options", c_int,
     [POINTER(TrapOptions), POINTER(EscapeResultStruct), POINTER(EscapeOptions)]),
    ("otf_height_fit_escapes", c_int,
     [POINTER(HeightFitStruct), _D, c_size_t, c_double, _D, _D, c_size_t]),
    ("otf_psd_options_init", c_int, [POINTER(PsdOptions), c_uint32]),
    ("otf_psd_calibrate", c_int,
     [POINTER(PsdResultStruct), POINTER(PsdOptions), _D, c_size_t, c_double]),
    ("otf_psd_spectrum", c_int,
     [_D, _D, _D, c_size_t, POINTER(c_size_t), POINTER(PsdOptions), _D, c_size_t, c_double]),
    ("otf_psd_drive_init", c_int, [POINTER(PsdDrive), c_uint32]),
    ("otf_psd_calibrate_active", c_int,
     [POINTER(PsdResultStruct), POINTER(PsdOptions), POINTER(PsdDrive), _D, _D, c_size_t,
      c_double]),
])

EscapeResult = result_tuple("EscapeResult", EscapeResultStruct, """\
The escape-force calibration of escape_calibrate (otf_escape_result; physics.md section 6).

Speeds are of the stage relative to the bead's fluid, at the ramps' height unless named
bulk; check converged before using any number.""", {
    "converged": "True if the maximum-likelihood fit converged; False: the numbers are the best estimate found, not to be used",
    "ramp_count": "ramps in the data",
    "escaped_count": "ramps in which the bead escaped; the others are right-censored at their top speed",
    "drag_point_count": "samples in the drag-method (stiffness) fit",
    "escape_velocity_um_s": "median escape speed of the fitted distribution at the ramps' height, um/s",
    "escape_velocity_err_um_s": "standard error of escape_velocity_um_s, um/s",
    "escape_velocity_low_um_s": "lower end of the confidence interval of the median, um/s",
    "escape_velocity_high_um_s": "upper end of the confidence interval of the median, um/s",
    "escape_velocity_spread_um_s": "standard deviation of the escape-speed distribution, um/s",
    "escape_velocity_spread_err_um_s": "standard error of the spread, um/s",
    "escape_velocity_spread_low_um_s": "lower end of the confidence interval of the spread, um/s",
    "escape_velocity_spread_high_um_s": "upper end of the confidence interval of the spread, um/s",
    "drag_pN_s_per_um": "drag coefficient gamma at the ramps' height (wall-corrected), pN s/um",
    "escape_force_pN": "escape force gamma * median escape speed, pN",
    "escape_force_err_pN": "standard error of escape_force_pN, pN",
    "stiffness_pN_per_um": "lateral trap stiffness by the drag method, kappa = gamma v / x, pN/um",
    "stiffness_err_pN_per_um": "standard error of stiffness_pN_per_um, pN/um",
    "bulk_escape_velocity_um_s": "the median escape speed referred to bulk fluid (no wall), um/s",
    "faxen_factor": "Faxen's wall factor gamma/gamma0 at working_height_um",
    "max_velocity_um_s": "highest safe stage speed at working_height_um: bulk median / faxen_factor * (1 - safety_margin), um/s",
    "governor_velocity_um_s": "stage speed at working_height_um whose escape probability is governor_escape_probability, um/s",
    "haptic_damping_Ns_per_mm": "haptic drag damping: the force cap over the stylus speed limit, at most the stable damping, N s/mm (physics.md section 4)",
})
HeightFit = result_tuple("HeightFit", HeightFitStruct, """\
The fit of escape speeds against nominal heights of height_fit (otf_height_fit): the bulk
escape speed and the offset of the nominal heights from the true ones.""", {
    "converged": "True if the fit converged; False: not to be used",
    "bulk_escape_velocity_um_s": "fitted escape speed far from the glass, um/s",
    "bulk_escape_velocity_err_um_s": "standard error of bulk_escape_velocity_um_s, um/s",
    "height_offset_um": "true centre height = nominal + height_offset_um, um",
    "height_offset_err_um": "standard error of height_offset_um, um",
    "rms_residual_um_s": "RMS of measured - model escape speeds, um/s",
})
PsdResult = result_tuple("PsdResult", PsdResultStruct, """\
The power-spectrum and equipartition calibration of psd_calibrate (otf_psd_result;
physics.md section 6): a Lorentzian with aliasing (and camera blur) fitted by maximum
likelihood to block-averaged periodograms (Berg-Sorensen and Flyvbjerg 2004).""", {
    "converged": "True if the fit converged; False: the numbers are not to be used",
    "block_count": "blocks whose periodograms were averaged",
    "fit_point_count": "averaged spectral points in the fit",
    "block_length": "samples per block actually used",
    "corner_frequency_hz": "fitted corner frequency f_c, Hz",
    "corner_frequency_err_hz": "standard error of corner_frequency_hz, Hz",
    "diffusion_um2_per_s": "fitted diffusion coefficient D, um^2/s",
    "diffusion_err_um2_per_s": "standard error of diffusion_um2_per_s, um^2/s",
    "diffusion_expected_um2_per_s": "Einstein's D = k_B T / gamma for the given radius, temperature and height, um^2/s; compare with the fitted one",
    "drag_pN_s_per_um": "drag coefficient gamma (wall-corrected when height_um > 0), pN s/um",
    "stiffness_pN_per_um": "trap stiffness 2 pi gamma f_c, pN/um",
    "stiffness_err_pN_per_um": "standard error of stiffness_pN_per_um, pN/um",
    "equipartition_stiffness_pN_per_um": "k_B T / var(x), pN/um (biased low by camera blur)",
    "equipartition_stiffness_err_pN_per_um": "standard error of the equipartition stiffness, pN/um",
    "is_calibration": "True when converged and no gate of quality failed: the numbers are a calibration",
    "quality": "PsdQuality bits: why it is not a calibration (the first four) and warnings (LOW_BACKING, DIFFUSION_OFF)",
    "detector": "the PsdDetector model used (NONE, DIODE, CAMERA)",
    "units": "the PsdUnits of the trace (UM, NM, VOLTS)",
    "chi2_per_dof": "M sum (P_obs / P_model - 1)^2 per degree of freedom; about 1 for a good fit",
    "backing_percent": "probability of a larger chi^2 under the model, percent (pylake's backing)",
    "fit_min_hz": "lowest frequency fitted, Hz",
    "fit_max_hz": "highest frequency fitted, Hz",
    "diode_frequency_hz": "photodiode filter frequency f_diode, fitted or fixed, Hz (0 without the diode)",
    "diode_frequency_err_hz": "standard error of diode_frequency_hz, Hz (0 when fixed)",
    "diode_alpha": "photodiode's instantaneous fraction alpha",
    "diode_alpha_err": "standard error of diode_alpha (0 when fixed)",
    "viscosity_pa_s": "the viscosity used for gamma, Pa s",
    "diffusion_V2_per_s": "volts: the fitted D, V^2/s (0 otherwise)",
    "diffusion_err_V2_per_s": "standard error of diffusion_V2_per_s, V^2/s",
    "displacement_sensitivity_um_per_V": "volts: Rd, um/V",
    "displacement_sensitivity_err_um_per_V": "standard error of Rd, um/V",
    "force_sensitivity_pN_per_V": "volts: Rf = Rd kappa, pN/V",
    "force_sensitivity_err_pN_per_V": "standard error of Rf, pN/V",
    "active": "True for an active calibration (psd_calibrate_active)",
    "drive_frequency_hz": "active: the stage's drive frequency, Hz",
    "drive_amplitude_um": "active: the stage's drive amplitude, um",
    "drive_power": "active: W_ex, the spike's power above the thermal spectrum, in the trace's unit^2",
    "drive_power_expected_um2": "active: W_th = A^2 / (2 (1 + f_c^2 / f_d^2)), um^2",
    "noise_floor_per_hz": "with noise_floor=1: the fitted white floor, um^2/Hz (V^2/Hz in volts), two-sided",
    "noise_floor_err_per_hz": "standard error of noise_floor_per_hz",
})


def _escape_options(opts: dict) -> EscapeOptions:
    return options(EscapeOptions, "otf_escape_options_init",
                   {k: int(v) if k == "distribution" else v for k, v in opts.items()})


def escape_options(**opts: Any) -> dict:
    """The escape-ramp options (the fields of otf_escape_options, calibration.h) as a
    dict: the library's defaults, overwritten by the given keywords. Only for reading
    them: escape_calibrate requires radius_um, temperature_c and working_height_um."""
    return options_dict(_escape_options(opts))


def escape_calibrate(ramp: Any, t_s: Any, stage_velocity_um_s: Any, offset_x_um: Any,
                     offset_y_um: Any, *, radius_um: float, temperature_c: float,
                     working_height_um: float, **opts: Any) -> Tuple[EscapeResult, np.ndarray]:
    """Escape-force calibration from the samples of one or more stage ramps
    (otf_escape_calibrate; physics.md section 6), as otf-calibrate escape.

    ramp: each sample's ramp id (whole numbers; samples of one ramp need not be adjacent).
    t_s: sample times, s. stage_velocity_um_s: the stage speed at each sample, um/s (its
    magnitude is used). offset_x_um, offset_y_um: the bead's offset from the trap centre,
    um; NaN marks a lost bead. All 1-D of one length, any real dtype (pandas columns too).

    radius_um: bead radius, um. temperature_c: water temperature, C (sets the viscosity).
    working_height_um: the bead centre's height above the glass where the rig works, um
    (sets the safe speed). These have no default: a wrong one gives a wrong force.
    Other keywords are the other fields of otf_escape_options (ramp_height_um,
    threshold_um, linear_fraction, distribution: EscapeDistribution, confidence,
    safety_margin, ...; see escape_options()).

    Returns (EscapeResult, per-ramp escape speeds in um/s in ascending ramp id, 0 for a
    ramp that did not escape); help(EscapeResult) lists every field with its unit. At least 3 escaped ramps are needed (OtfError E_DOMAIN)."""
    r = _arrays.int32_vector("ramp", ramp)
    arrays = [("t_s", _arrays.vector("t_s", t_s)),
              ("stage_velocity_um_s", _arrays.vector("stage_velocity_um_s", stage_velocity_um_s)),
              ("offset_x_um", _arrays.vector("offset_x_um", offset_x_um)),
              ("offset_y_um", _arrays.vector("offset_y_um", offset_y_um))]
    _arrays.same_length(("ramp", r), *arrays)
    o = _escape_options(dict(opts, radius_um=radius_um, temperature_c=temperature_c,
                             working_height_um=working_height_um))
    per_ramp = np.zeros(len(np.unique(r)))
    out = result(EscapeResultStruct)
    call("otf_escape_calibrate", ctypes.byref(out), _arrays.dptr(per_ramp), len(per_ramp),
         ctypes.byref(o), _arrays.iptr(r), *[_arrays.dptr(a) for _, a in arrays], len(r))
    return EscapeResult.of(out), per_ramp


def escape_trap_options(fit: EscapeResult, *, radius_um: float, temperature_c: float,
                        working_height_um: float, stiffness_z_pN_per_um: Optional[float] = None,
                        **opts: Any) -> dict:
    """Trap options for Trap(**...) from fit, the EscapeResult of escape_calibrate
    (otf_escape_trap_options):
    the measured lateral stiffness and escape force, with the bead and water of the
    calibration. Give the same radius_um, temperature_c, working_height_um and options as
    to escape_calibrate. stiffness_z_pN_per_um, pN/um, keeps the trap model's default
    unless given (ramps in x-y do not measure it)."""
    t = options(TrapOptions, "otf_trap_options_init",
                {} if stiffness_z_pN_per_um is None
                else {"stiffness_z_pN_per_um": stiffness_z_pN_per_um})
    r = fit.struct()
    o = _escape_options(dict(opts, radius_um=radius_um, temperature_c=temperature_c,
                             working_height_um=working_height_um))
    call("otf_escape_trap_options", ctypes.byref(t), ctypes.byref(r), ctypes.byref(o))
    return options_dict(t)


def height_fit(radius_um: float, nominal_height_um: Any,
               escape_velocity_um_s: Any) -> Tuple[HeightFit, np.ndarray]:
    """Fits v(h) = v_bulk / faxen(radius_um, h_nominal + offset) to escape speeds measured
    at >= 3 nominal centre heights (otf_height_fit_escapes; physics.md section 6), as
    otf-calibrate heights.

    radius_um: bead radius, um. nominal_height_um: the nominal centre heights, um.
    escape_velocity_um_s: the escape speed measured at each, um/s (1-D, one length).
    Returns (HeightFit, residuals measured - model in um/s)."""
    h = _arrays.vector("nominal_height_um", nominal_height_um)
    v = _arrays.vector("escape_velocity_um_s", escape_velocity_um_s)
    _arrays.same_length(("nominal_height_um", h), ("escape_velocity_um_s", v))
    residuals = np.empty(len(h))
    out = result(HeightFitStruct)
    call("otf_height_fit_escapes", ctypes.byref(out), _arrays.dptr(residuals), len(h),
         radius_um, _arrays.dptr(h), _arrays.dptr(v), len(h))
    return HeightFit.of(out), residuals


def psd_options(**opts: Any) -> dict:
    """The power-spectrum options (the fields of otf_psd_options, calibration.h) as a
    dict: the library's defaults, overwritten by the given keywords. Only for reading
    them: psd_calibrate requires radius_um and temperature_c."""
    return options_dict(options(PsdOptions, "otf_psd_options_init", opts))


def _psd_options(radius_um: float, temperature_c: float, opts: dict) -> PsdOptions:
    return options(PsdOptions, "otf_psd_options_init",
                   dict(opts, radius_um=radius_um, temperature_c=temperature_c))


def psd_calibrate(x_um: Any, *, sample_rate_hz: float, radius_um: float,
                  temperature_c: float, **opts: Any) -> PsdResult:
    """Power-spectrum and equipartition calibration of a trace of the bead's position
    (otf_psd_calibrate; physics.md section 6), as otf-calibrate psd.

    x_um: positions along one axis, um (1-D, any real dtype). sample_rate_hz: the
    sampling rate, Hz. radius_um: bead radius, um. temperature_c: water temperature, C.
    These three have no default: a wrong one gives a wrong stiffness.
    Other keywords are the other fields of otf_psd_options: height_um (centre above the
    glass for Faxen's correction; 0 = bulk), camera_exposure_s (camera blur), fit_min_hz,
    fit_max_hz, block_length, hydrodynamic (1: the hydrodynamically correct spectrum),
    bead_density_kg_m3, fluid_density_kg_m3, detector (PsdDetector: DIODE fits a
    photodiode's filter, with diode_frequency_hz / diode_alpha + diode_alpha_fixed to fix
    it), units (PsdUnits: UM, NM, VOLTS - volts give Rd and Rf), viscosity_pa_s (0 = water
    at temperature_c), noise_floor (1: a fitted white floor, a camera's localisation noise);
    see psd_options(). Check is_calibration before using the numbers.

    Returns a PsdResult: corner frequency, diffusion, stiffness and their errors
    (help(PsdResult) lists every field with its unit)."""
    x = _arrays.vector("x_um", x_um)
    o = _psd_options(radius_um, temperature_c, opts)
    out = result(PsdResultStruct)
    call("otf_psd_calibrate", ctypes.byref(out), ctypes.byref(o), _arrays.dptr(x), len(x),
         sample_rate_hz)
    return PsdResult.of(out)


def psd_calibrate_active(signal: Any, *, sample_rate_hz: float, radius_um: float,
                         temperature_c: float, stage_um: Any = None, drive_frequency_hz: float = 0.0,
                         drive_amplitude_um: float = 0.0, **opts: Any) -> PsdResult:
    """Active calibration (otf_psd_calibrate_active; Tolic-Norrelykke et al. 2006;
    physics.md section 6), as otf-calibrate active: the detector trace recorded while the
    stage oscillates sinusoidally along the same axis.

    signal: the detector's trace (1-D; volts for a photodiode, with units=PsdUnits.VOLTS).
    sample_rate_hz: Hz. temperature_c: water temperature, C (k_B T). radius_um: bead
    radius, um: it only gives diffusion_expected_um2_per_s - Rd, kappa and the drag come
    from the drive's spike. The drive: stage_um, the stage's position along the axis (1-D,
    the same length), or drive_frequency_hz (Hz) and drive_amplitude_um (um), or both.
    Other keywords are the fields of otf_psd_options (units, detector, ...).
    Returns a PsdResult with active = 1 and the drive_* fields."""
    x = _arrays.vector("signal", signal)
    stage = None if stage_um is None else _arrays.vector("stage_um", stage_um)
    if stage is not None:
        _arrays.same_length(("signal", x), ("stage_um", stage))
    o = _psd_options(radius_um, temperature_c, opts)
    d = options(PsdDrive, "otf_psd_drive_init",
                {"frequency_hz": drive_frequency_hz, "amplitude_um": drive_amplitude_um})
    out = result(PsdResultStruct)
    call("otf_psd_calibrate_active", ctypes.byref(out), ctypes.byref(o), ctypes.byref(d),
         _arrays.dptr(x), None if stage is None else _arrays.dptr(stage), len(x), sample_rate_hz)
    return PsdResult.of(out)


def psd_spectrum(x_um: Any, *, sample_rate_hz: float, radius_um: float,
                 temperature_c: float, **opts: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The averaged spectrum that psd_calibrate fits (otf_psd_spectrum), with the same
    arguments: x_um, the trace (um); sample_rate_hz (Hz); radius_um (um); temperature_c
    (C); the other fields of otf_psd_options as keywords. Returns (frequency in Hz,
    measured power and fitted model in um^2/Hz, two-sided), each 1-D."""
    x = _arrays.vector("x_um", x_um)
    o = _psd_options(radius_um, temperature_c, opts)
    count = c_size_t()
    args = (ctypes.byref(count), ctypes.byref(o), _arrays.dptr(x), len(x), sample_rate_hz)
    call("otf_psd_spectrum", None, None, None, 0, *args)
    f, p, m = (np.empty(count.value) for _ in range(3))
    call("otf_psd_spectrum", _arrays.dptr(f), _arrays.dptr(p), _arrays.dptr(m), len(f), *args)
    return f, p, m
