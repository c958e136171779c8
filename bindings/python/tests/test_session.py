"""The rig session (otforce/session.h) from Python: a whole simulated session to binding
(the library's trap model holds the bead, its synthetic camera renders the frames, which
arrive 80 ms after their exposure), and the rules a user meets first."""
import ctypes
import math

import numpy as np
import pytest

import otforce
from otforce import session as S
from otforce.calibration import EscapeResultStruct

PX = 0.2
BEAM = (16.0, 16.0, 41.925)
START = np.array([40.0, 40.0, 40.0])


class Rig:
    """The simulated rig: a stage with a 2 ms lag, a bead in the trap model, an anchor and
    an obstacle on the coverslip, and a camera."""

    def __init__(self, seed=5):
        self.stage = START.copy()
        self.offset = np.zeros(3)
        self.trap = otforce.Trap(height_um=1.925)
        self.trap.seed(seed)
        self.anchor = np.array([-24.0, -36.0])
        self.obstacle = np.array([-20.0, -30.0])

    def step(self, target, dt=0.001):
        before = self.stage.copy()
        self.stage += (np.asarray(target) - self.stage) * (1 - math.exp(-dt / 0.002))
        self.offset = self.trap.step(self.offset, (self.stage - before) / dt, dt)

    def render(self, seed):
        spheres = [((self.anchor[0] + self.stage[0]) / PX, (self.anchor[1] + self.stage[1]) / PX,
                    1.845 / PX, otforce.SphereKind.ANCHOR),
                   ((self.obstacle[0] + self.stage[0]) / PX, (self.obstacle[1] + self.stage[1]) / PX,
                    1.8 / PX, otforce.SphereKind.MOBILE),
                   ((BEAM[0] + self.offset[0]) / PX, (BEAM[1] + self.offset[1]) / PX, 1.75 / PX,
                    otforce.SphereKind.MOBILE)]
        return otforce.vision.render(spheres, 160, 160, seed=seed)


def test_a_whole_session_to_binding():
    rig = Rig()
    t = 50.0
    with otforce.Session(START, beam_camera_um=BEAM) as s:
        for k in range(3):
            s.tick(t, [0, 0, 0])
            s.frame(rig.render(100 + k), t)
            t += 0.033
        anchors = [k for k in s.spheres() if k.role == otforce.Role.ANCHOR]
        assert len(anchors) == 1 and len(s.spheres()) == 3
        s.set_binding(anchors[0].id, [90.0])
        with s.scene() as scene:
            site = scene.binding_sites()[0]
        assert site[1] == pytest.approx(-36 + 1.845 + 1.75, abs=0.1)
        aim = site[:2] + 0.05 * (rig.anchor - site[:2]) / 3.595
        start = np.array([-24.0, -24.0])
        pending, events, t0, measured = [], [], t, (START.copy(), t)
        for tick in range(10000):
            progress = min(1.0, tick * 0.001 * 12.0 / np.linalg.norm(aim - start))
            stylus = np.append(progress * (aim - start) / 0.6, 0.0)
            if tick % 100 == 0:
                measured = (rig.stage.copy(), t)
            out = s.tick(t, stylus, buttons=1 if 5 <= tick < 40 else 0, stage_measured_um=measured[0],
                         stage_measured_age_s=t - measured[1])
            assert np.linalg.norm(out.force_N) <= 2.0 + 1e-12
            rig.step(out.stage_target_um)
            t += 0.001
            if tick % 33 == 0:
                pending.append((rig.render(1000 + tick), t))
            if pending and t >= pending[0][1] + 0.080:
                image, exposed = pending.pop(0)
                s.frame(image, exposed)
            events += s.events()
            if any(e.kind == otforce.EventKind.BOUND for e in events):
                break
        kinds = [e.kind for e in events]
        assert otforce.EventKind.ENGAGED in kinds and otforce.EventKind.BOUND in kinds
        assert otforce.EventKind.ESCAPED not in kinds
        summary = s.summary()
        assert summary.outcome == otforce.SessionOutcome.BOUND and summary.valid
        assert summary.frames_refused == 0 and summary.faulted_ticks == 0
        assert s.outcome_text == "bound"
        assert 0.5 < summary.outcome_s - t0 < 3.0
        # After the outcome: zero force, whatever the hand does.
        after = s.tick(t, [10, 10, 0], buttons=1)
        assert np.array_equal(after.force_N, np.zeros(3))
        assert after.session_flags & otforce.SessionFlag.BOUND


def test_a_session_needs_the_beam_position():
    with pytest.raises(otforce.OtfError, match="beam_camera_um is not set") as e:
        otforce.Session(START)
    assert e.value.status == otforce.Status.E_INVALID_ARG


def test_a_device_failure_is_the_outcome_with_its_message():
    rig = Rig()
    with otforce.Session(START, beam_camera_um=BEAM) as s:
        for k in range(3):
            s.tick(50 + 0.01 * k, [0, 0, 0])
            s.frame(rig.render(k), 50 + 0.01 * k)
        s.set_goal([-20, -20, 1.925])
        s.engage()
        s.tick(50.03, [0, 0, 0])
        s.set_device_message(otforce.TeleopFault.STAGE, "/dev/ttyUSB0: unplugged")
        out = s.tick(50.031, [1, 0, 0], stage_status=otforce.Status.E_DISCONNECTED)
        assert np.array_equal(out.force_N, np.zeros(3))
        s.finish(otforce.FinishReason.TIME_LIMIT)
        summary = s.summary()
        assert summary.outcome == otforce.SessionOutcome.DEVICE_FAILURE and not summary.valid
        assert summary.failed_device == otforce.TeleopFault.STAGE
        assert summary.invalid_reasons & otforce.SessionInvalid.DEVICE_LOST
        assert s.outcome_text == "device failure: stage: /dev/ttyUSB0: unplugged"
        with pytest.raises(otforce.OtfError, match="has ended"):
            s.engage()


def test_the_speed_limit_comes_from_an_escape_fit():
    fit = EscapeResultStruct(struct_size=ctypes.sizeof(EscapeResultStruct), converged=1,
                             governor_velocity_um_s=31.5, haptic_damping_Ns_per_mm=0.004)
    with otforce.Session(START, beam_camera_um=BEAM, escape=fit) as s:
        assert s.options["max_speed_um_s"] == 31.5 and s.options["damping_N_s_per_mm"] == 0.004
    assert S.governor_options_from_escape(fit)["max_speed_um_s"] == 31.5
    fit.converged = 0
    with pytest.raises(otforce.OtfError, match="did not converge"):
        otforce.Session(START, beam_camera_um=BEAM, escape=fit)


def test_the_scene_outlives_the_session():
    rig = Rig()
    s = otforce.Session(START, beam_camera_um=BEAM)
    for k in range(3):
        s.frame(rig.render(k), 50 + 0.01 * k)
    s.set_binding([k for k in s.spheres() if k.role == otforce.Role.ANCHOR][0].id, [90.0, 180.0])
    scene = s.scene()
    s.close()
    assert scene.binding_sites().shape == (2, 3)
    scene.close()


def test_the_measured_trap_force_from_python():
    """A bead held 0.1 um off the beam: the filtered trap force pulls it back (-kappa x, 1 pN
    at the trap of a calibration with 10 pN/um); bad modes and gains are refused."""
    trap = otforce.Trap(stiffness_x_pN_per_um=10.0, escape_force_pN=3.3)
    with otforce.Session(START, beam_camera_um=BEAM, trap=trap, feedback_mode=otforce.FeedbackMode.TRAP,
                         feedback_gain_N_per_pN=0.4) as s:
        assert s.options["trap_stiffness_pN_per_um"] == (10.0, 10.0, 2.5)
        for k in range(200):
            out = s.tick(50 + 0.001 * k, [0, 0, 0], bead_offset_um=[0.1, 0, 0])
        assert out.trap_force_pN[0] == pytest.approx(-1.0, rel=0.02)
        assert not out.session_flags & otforce.SessionFlag.TRAP_STALE
        s.bead_offset([0.1, 0, 0], 50.2)
        s.tick(50.2005, [0, 0, 0])
        summary = s.summary()
        assert summary.bead_offsets == 201 and summary.bead_offsets_refused == 0
        assert 0.005 < summary.filter_delay_s < 0.05
        assert summary.brownian_force_pN == pytest.approx(0.201, abs=0.002)
        with pytest.raises(otforce.OtfError, match="feedback mode"):
            s.set_feedback(5, 0.4)
        with pytest.raises(otforce.OtfError, match="gain"):
            s.set_feedback(otforce.FeedbackMode.BOTH, -1.0)
        with pytest.raises(otforce.OtfError, match="not finite"):
            s.bead_offset([math.nan, 0, 0], 50.3)
        s.set_feedback(otforce.FeedbackMode.BOTH, 1.0)
