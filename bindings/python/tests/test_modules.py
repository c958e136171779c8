"""The bindings of trap, learning, calibration, metrics and teleop, against synthetic data
of known truth (tests/data, README there) and against the library's error paths."""
import numpy as np
import pytest

import otforce
from otforce import calibration, learning, metrics
from conftest import SOURCE, paper_scene

DATA = SOURCE / "tests" / "data"


# The example data's bead and water (tests/data/README.md); the bindings require them.
BEAD = dict(radius_um=1.75, temperature_c=20.0)
ESCAPE = dict(BEAD, working_height_um=1.925)


def columns(name):
    """The columns of a CSV as the structured array's own (strided) views, as a NumPy user
    would pass them."""
    a = np.genfromtxt(DATA / name, delimiter=",", names=True)
    return {n: a[n] for n in a.dtype.names}


def test_trap_force_peaks_at_the_escape_force():
    with otforce.Trap(stiffness_x_pN_per_um=10, escape_force_pN=3.3) as trap:
        assert trap.options["escape_force_pN"] == 3.3
        x = np.linspace(0, 1.5, 301)
        f = trap.restoring_force(np.column_stack([x, 0 * x, 0 * x]))
        assert f[1, 0] == pytest.approx(-10 * x[1], rel=1e-4)      # Hooke near the centre
        assert -f[:, 0].min() == pytest.approx(3.3, rel=1e-4)       # peak = escape force
        assert trap.escaped([x[-1], 0, 0]) and not trap.escaped([0.1, 0, 0])
        gamma = trap.drag([[1.0, 0, 0]])[0, 0]
        assert gamma == pytest.approx(6 * np.pi * otforce.physics.water_viscosity(20) * 1.75,
                                      rel=1e-12)


def test_trap_steps_are_seeded_and_equipartitioned():
    with otforce.Trap() as a, otforce.Trap() as b:
        a.seed(7)
        b.seed(7)
        da, db, xs = np.zeros(3), np.zeros(3), []
        for _ in range(4000):
            da, db = a.step(da, [0, 0, 0], 2e-4), b.step(db, [0, 0, 0], 2e-4)
            xs.append(da[0])
        assert np.array_equal(da, db)             # one seed, one trajectory
        # Equipartition, k_B T / kappa (physics.md section 6), on the decorrelated tail.
        kT = 1.380649e-23 * 293.15 * 1e18        # pN um
        assert np.var(xs[500:]) == pytest.approx(kT / 10, rel=0.35)
        with pytest.raises(otforce.OtfError) as e:
            a.step([0, 0, 0], [0, 0, 0], 1.0)     # does not resolve gamma/kappa
        assert e.value.status == otforce.Status.E_DOMAIN and "otf_trap_step" in e.value.message
        with pytest.raises(ValueError):
            a.seed(-1)
        with pytest.raises(ValueError, match=r"\(N, 3\)"):
            a.restoring_force([1.0, 2.0, 3.0])


def test_learning_curve_recovers_the_papers_curve():
    t = columns("trials.csv")
    fit = learning.fit_curve(t["trial"], t["value"])
    assert fit.converged
    assert fit.a == pytest.approx(0.58, abs=3 * fit.a_err + 0.02)
    assert fit.b == pytest.approx(0.24, abs=3 * fit.b_err + 0.02)
    assert fit.c == pytest.approx(0.52, abs=3 * fit.c_err + 0.01)
    assert fit.steady_state_trial == int(np.ceil(fit.steady_state_x))
    # The default averages the three operators' rows per trial, as otf-learn and MATLAB do.
    assert (fit.point_count, fit.trial_count) == (20, 20)
    rows = learning.fit_curve(t["trial"], t["value"], all_rows=True)
    assert rows.point_count == 60 and rows.r2 < fit.r2 - 0.05
    with pytest.raises(otforce.OtfError) as e:
        learning.fit_curve([1, 2, 3], [1, 2, 3])
    assert e.value.status == otforce.Status.E_DOMAIN
    with pytest.raises(otforce.OtfError) as e:
        learning.fit_curve([1, 2, 3, 4], [1, np.nan, 3, 4])
    assert e.value.status == otforce.Status.E_INVALID_ARG
    with pytest.raises(ValueError, match="one length"):
        learning.fit_curve([1, 2, 3, 4], [1, 2, 3])
    # Integer trials, float32 values: the same fit as float64.
    t = np.repeat(np.arange(1, 9), 2)
    y = 2.0 * np.exp(-0.4 * t) + 1.0 + 0.01 * np.tile([1.0, -1.0], 8)
    exact = learning.fit_curve(t.astype(float), y)
    assert learning.fit_curve(t, y.astype(np.float32)).a == pytest.approx(exact.a, rel=1e-5)


def test_escape_calibration_recovers_the_trap():
    r = columns("ramps.csv")
    fit, per_ramp = calibration.escape_calibrate(
        r["ramp"], r["t_s"], r["stage_velocity_um_s"], r["offset_x_um"],
        r["offset_y_um"], **ESCAPE)
    assert fit.converged and fit.ramp_count == fit.escaped_count == 20
    assert per_ramp.shape == (20,) and np.all(per_ramp > 50)
    assert fit.escape_force_pN == pytest.approx(3.3, abs=3 * fit.escape_force_err_pN)
    assert fit.stiffness_pN_per_um == pytest.approx(10, abs=3 * fit.stiffness_err_pN_per_um)
    trap = calibration.escape_trap_options(fit, stiffness_z_pN_per_um=3.0, **ESCAPE)
    assert trap["stiffness_x_pN_per_um"] == fit.stiffness_pN_per_um
    assert trap["escape_force_pN"] == fit.escape_force_pN
    assert trap["stiffness_z_pN_per_um"] == 3.0
    with otforce.Trap(**trap) as t:
        assert t.options == trap
    logistic, _ = calibration.escape_calibrate(
        r["ramp"].astype(np.int32), r["t_s"], r["stage_velocity_um_s"], r["offset_x_um"],
        r["offset_y_um"], distribution=otforce.EscapeDistribution.LOGISTIC, **ESCAPE)
    assert logistic.escape_velocity_um_s == pytest.approx(fit.escape_velocity_um_s, rel=0.05)
    with pytest.raises(TypeError, match="unknown option 'radius'"):
        calibration.escape_calibrate([0], [0.0], [0.0], [0.0], [0.0], radius=1, **ESCAPE)
    # No safe default for the bead, the water or the working height.
    for missing in ESCAPE:
        given = {k: v for k, v in ESCAPE.items() if k != missing}
        with pytest.raises(TypeError, match=missing):
            calibration.escape_calibrate(r["ramp"], r["t_s"], r["stage_velocity_um_s"],
                                         r["offset_x_um"], r["offset_y_um"], **given)
    with pytest.raises(ValueError, match=r"ramp\[1\] is 0.5"):
        calibration.escape_calibrate([0, 0.5], [0.0, 1.0], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0],
                                     **ESCAPE)
    with pytest.raises(otforce.OtfError) as e:
        calibration.escape_calibrate([0, 0], [0.0, 1.0], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0],
                                     **ESCAPE)
    assert e.value.status == otforce.Status.E_DOMAIN


def test_height_fit_recovers_the_focus_offset():
    h = columns("heights.csv")
    fit, residuals = calibration.height_fit(1.75, h["nominal_height_um"],
                                            h["escape_velocity_um_s"])
    assert fit.converged
    assert fit.height_offset_um == pytest.approx(1.6, abs=3 * fit.height_offset_err_um)
    assert fit.bulk_escape_velocity_um_s == pytest.approx(
        100, abs=3 * fit.bulk_escape_velocity_err_um_s)
    assert np.sqrt(np.mean(residuals ** 2)) == pytest.approx(fit.rms_residual_um_s, rel=1e-9)


def test_psd_calibration_and_spectrum():
    x = columns("trace.csv")["x_um"]
    fit = calibration.psd_calibrate(x, sample_rate_hz=5000.0, **BEAD)
    assert fit.converged
    assert fit.corner_frequency_hz == pytest.approx(48.2, abs=3 * fit.corner_frequency_err_hz)
    assert fit.stiffness_pN_per_um == pytest.approx(10, abs=3 * fit.stiffness_err_pN_per_um)
    f, p, m = calibration.psd_spectrum(x, sample_rate_hz=5000.0, **BEAD)
    assert f.shape == p.shape == m.shape and len(f) == fit.block_length // 2 - 1
    assert f[0] > 0 and f[-1] < 2500 and np.all(np.diff(f) > 0)
    assert np.all(m > 0) and np.mean(p / m) == pytest.approx(1, abs=0.05)
    assert calibration.psd_options()["radius_um"] == 1.75
    with pytest.raises(otforce.OtfError) as e:
        calibration.psd_calibrate(x[:100], sample_rate_hz=5000.0, **BEAD)
    assert e.value.status == otforce.Status.E_DOMAIN
    for missing in ("sample_rate_hz", "radius_um", "temperature_c"):
        given = {k: v for k, v in dict(BEAD, sample_rate_hz=5000.0).items() if k != missing}
        with pytest.raises(TypeError, match=missing):
            calibration.psd_calibrate(x, **given)
    # Fit quality and units: the same trace in nm, and as volts of a 0.5 um/V detector.
    assert fit.is_calibration and 0.8 < fit.chi2_per_dof < 1.2 and fit.backing_percent > 1
    assert fit.quality == 0 and fit.detector == otforce.PsdDetector.NONE
    nm = calibration.psd_calibrate(x * 1000, sample_rate_hz=5000.0, units=otforce.PsdUnits.NM, **BEAD)
    assert nm.stiffness_pN_per_um == pytest.approx(fit.stiffness_pN_per_um, rel=1e-6)
    volts = calibration.psd_calibrate(x / 0.5, sample_rate_hz=5000.0, units=otforce.PsdUnits.VOLTS, **BEAD)
    assert volts.displacement_sensitivity_um_per_V == pytest.approx(
        0.5, abs=3 * volts.displacement_sensitivity_err_um_per_V)
    assert volts.force_sensitivity_pN_per_V == pytest.approx(
        volts.displacement_sensitivity_um_per_V * volts.stiffness_pN_per_um, rel=1e-9)


def test_active_calibration_from_the_drive():
    """A drive of 100 nm at 20 Hz added to trace.csv's bead (f_c 48 Hz) as the fluid moves
    it: the binding passes the stage trace, and Rd comes back near 1 um/um whatever the
    radius given."""
    x = columns("trace.csv")["x_um"]
    t = np.arange(1, len(x) + 1) / 5000.0
    stage = 0.1 * np.sin(2 * np.pi * 20 * t)
    fc = 48.2
    response = 0.1 * 20 / np.hypot(fc, 20) * np.sin(2 * np.pi * 20 * t + np.arctan2(fc, 20))
    r = calibration.psd_calibrate_active(x + response, sample_rate_hz=5000.0, radius_um=1.0,
                                         temperature_c=20.0, stage_um=stage)
    assert r.active and r.drive_frequency_hz == pytest.approx(20, rel=1e-3)
    assert r.drive_amplitude_um == pytest.approx(0.1, rel=1e-3)
    assert r.displacement_sensitivity_um_per_V == pytest.approx(
        1.0, abs=3 * r.displacement_sensitivity_err_um_per_V + 0.02)


CONTACT_UM = 1.845 + 1.75


def straight(x_from, x_to, y=20.0, n=51, duration_s=5.0):
    x = np.linspace(x_from, x_to, n)
    return np.linspace(0.0, duration_s, n), np.column_stack(
        [x, np.full_like(x, y), np.full_like(x, 1.9)])


def test_metrics_of_a_clean_approach():
    """From -x to touching the anchor at its 180 deg site: no steering contact, bound."""
    with paper_scene(site=1) as scene:
        t, p = straight(10.0, 20.0 - CONTACT_UM)
        m = metrics.trial(scene, t, p)
        assert m.bound and m.completion_time_s == pytest.approx(5.0)
        assert m.steering_contact_s == 0 and m.steering_max_penetration_um == 0
        assert m.final_angle_deg == pytest.approx(0, abs=1e-9)
        assert m.final_elevation_um == pytest.approx(0, abs=1e-12)
        with pytest.raises(otforce.OtfError) as e:
            metrics.trial(scene, t[::-1].copy(), p)
        assert e.value.status in (otforce.Status.E_INVALID_ARG, otforce.Status.E_DOMAIN)
        with pytest.raises(ValueError, match="one length"):
            metrics.trial(scene, t[:3], p)


def test_metrics_of_a_path_through_the_obstacle():
    """Along y = 20 from +x the sphere grazes the obstacle at (27, 17), 3 um off the path:
    contact while |x - 27| < sqrt(3.55^2 - 3^2), penetration up to 0.55 um. Approaching
    the 0 deg site from +x, the final angle is 0."""
    with paper_scene(site=0) as scene:
        t, p = straight(30.0, 20.0 + CONTACT_UM)
        m = metrics.trial(scene, t, p)
        speed = (30.0 - 20.0 - CONTACT_UM) / 5.0
        assert m.steering_contact_s == pytest.approx(
            2 * np.sqrt(3.55 ** 2 - 9) / speed, abs=0.1 + 1e-9)
        assert 0.5 < m.steering_max_penetration_um <= 0.55 + 1e-12
        assert m.bound and m.final_angle_deg == pytest.approx(0, abs=1e-9)


def test_teleop_tick_steers_and_faults():
    with paper_scene() as scene, otforce.Frames() as frames, \
            otforce.Guidance(scene, frames) as g, \
            otforce.Governor([40, 40, 40]) as gov, \
            otforce.Teleop(g, gov, frames, beam_camera_um=(75, 52, 41.9)) as tele:
        tele.engage([0, 0, 0], 0.0)
        out = tele.tick(0.001, [0, 0, 0])
        assert out.flags & otforce.TeleopFlag.ENGAGED
        assert np.allclose(out.trapped_um, np.array([75, 52, 41.9]) - 40)
        moved = tele.tick(0.002, [1e-3, 0, 0])
        assert moved.trapped_um[0] > out.trapped_um[0]
        stale = tele.tick(0.003, [1e-3, 0, 0], haptic_age_s=1.0)
        assert stale.flags & otforce.TeleopFlag.FAULTED
        assert np.array_equal(stale.force_N, np.zeros(3))
        held = tele.tick(0.004, [5, 5, 0], faults=otforce.TeleopFault.STAGE)
        assert np.array_equal(held.stage_target_um, stale.stage_target_um)
        tele.disengage()
        assert not tele.tick(0.005, [0, 0, 0]).flags & otforce.TeleopFlag.ENGAGED
        with pytest.raises(TypeError, match="unknown option"):
            otforce.Teleop(g, gov, frames, beam_um=(0, 0, 0))
        with pytest.raises(ValueError, match="3 values"):
            otforce.Teleop(g, gov, frames, beam_camera_um=(0, 0))
        with pytest.raises(otforce.OtfError, match="beam_camera_um is not set"):
            otforce.Teleop(g, gov, frames)
        # The teleop keeps its guidance and governor alive (common.h, "Ownership").
        gov.close()
        g.close()
        tele.engage([0, 0, 0], 0.006)
        assert tele.tick(0.007, [0, 0, 0]).flags & otforce.TeleopFlag.ENGAGED


# --- vision (otforce/vision.h) ----------------------------------------------------------

def test_vision_finds_rendered_spheres_with_their_classes():
    truth = [(40.3, 50.7, 9.0, otforce.SphereKind.MOBILE), (90.2, 60.1, 8.5, otforce.SphereKind.ANCHOR),
             (60.0, 110.4, 9.5, otforce.SphereKind.MOBILE)]
    frame = otforce.vision.render(truth, 160, 160, snr=50, seed=3)
    assert frame.dtype == np.uint16 and frame.shape == (160, 160)
    with otforce.vision.Vision() as vision:
        found = vision.detect(frame)
    assert len(found) == 3
    for x, y, r, kind in truth:
        best = min(found, key=lambda s: (s.x_px - x) ** 2 + (s.y_px - y) ** 2)
        assert abs(best.x_px - x) < 0.1 and abs(best.y_px - y) < 0.1 and abs(best.radius_px - r) < 0.2
        assert best.kind == kind
        assert best.x_um == pytest.approx(best.x_px * 0.2)


def test_vision_models_and_new_fields():
    # A dark disc in bright field: found as one, with a real standard error and a quality.
    frame = otforce.vision.render([(40.3, 38.6, 10.0)], 96, 80, model=otforce.ImageModel.DARK_DISC,
                                  background_e=4000, seed=2)
    with otforce.vision.Vision(contrast=otforce.Contrast.AUTO) as vision:
        (s,) = vision.detect(frame)
    assert s.model == otforce.ImageModel.DARK_DISC
    assert abs(s.x_px - 40.3) < 0.1 and abs(s.radius_px - 10.0) < 0.2
    assert 0 < s.sigma_px < 0.2 and not s.flags & otforce.SphereFlag.NO_SIGMA
    assert 0.5 < s.quality <= 1.0


def test_vision_without_a_fit():
    # Refine.RADIAL: the same sphere found without a fit, flagged so, and the option read back.
    frame = otforce.vision.render([(40.3, 38.6, 10.0)], 96, 80, seed=2)
    with otforce.vision.Vision(refine=otforce.Refine.RADIAL) as vision:
        (s,) = vision.detect(frame)
        assert vision.options["refine"] == otforce.Refine.RADIAL
    assert s.flags & otforce.SphereFlag.NO_FIT and s.model == otforce.ImageModel.BRIGHT_DISC
    assert abs(s.x_px - 40.3) < 0.15 and abs(s.y_px - 38.6) < 0.15 and abs(s.radius_px - 10.0) < 0.3
    assert 0 < s.sigma_px < 0.2
    with pytest.raises(otforce.OtfError):
        otforce.vision.Vision(refine=2)


def test_vision_8bit_and_empty_frames():
    frame = otforce.vision.render([(30, 30, 8)], 64, 64, pixel_format=otforce.PixelFormat.GRAY8, seed=1)
    assert frame.dtype == np.uint8
    with otforce.vision.Vision() as vision:
        assert len(vision.detect(frame)) == 1
        assert vision.detect(np.full((64, 64), 10, dtype=np.uint8)) == []


def test_vision_regions_and_a_followed_bead():
    frame = otforce.vision.render([(30.3, 40.6, 8.0), (120.2, 110.7, 9.0)], 160, 160, seed=2)
    with otforce.vision.Vision() as vision:
        (s,) = vision.detect_roi(frame, x=80, y=70, width=80, height=90)
        assert abs(s.x_px - 120.2) < 0.1 and abs(s.y_px - 110.7) < 0.1
        for seed in range(3):
            (s,) = vision.detect_roi(otforce.vision.render([(30.3, 40.6, 8.0)], 64, 64, seed=seed),
                                     single_sphere=1)
            assert abs(s.x_px - 30.3) < 0.15
        with pytest.raises(otforce.OtfError):
            vision.detect_roi(frame, x=150, width=20)


def test_vision_refuses_bad_frames():
    with otforce.vision.Vision() as vision:
        with pytest.raises(TypeError, match="uint8 or uint16"):
            vision.detect(np.zeros((8, 8), dtype=np.float32))
        with pytest.raises(ValueError, match="2-D"):
            vision.detect(np.zeros((8, 8, 3), dtype=np.uint8))
        with pytest.raises(TypeError, match="scale you mean"):
            vision.detect(np.zeros((8, 8), dtype=np.int16))
        with pytest.raises(otforce.OtfError) as e:
            otforce.vision.Vision(min_radius_px=20, max_radius_px=10)
        assert e.value.status == otforce.Status.E_DOMAIN or e.value.status == otforce.Status.E_INVALID_ARG


def test_tracker_keeps_ids_and_ties_the_trapped_sphere_to_the_beam():
    with otforce.vision.Tracker() as tracker:
        ids = None
        for k in range(10):
            spheres = [(20 + k, 20, 8), (60, 60 + 0.5 * k, 8)]
            tracks = tracker.update(spheres, beam_px=(20 + k, 20))
            now = [t.id for t in tracks]
            ids = ids or now
            assert now == ids
        assert tracker.trapped_id == ids[0]
