"""A whole rig session from Python through the drivers, as a lab script would run a real rig:
the sim: stage, camera and haptic device share one simulated world (its trap holds the bead,
its camera renders the specimen at 30 frames/s, its operator model holds the stylus), the
session turns the camera's frames into the scene and each stylus sample into a force and a
stage target. Only the URIs would change on a real rig. The world runs on a manual clock, so
the run is the same on a loaded machine."""
import numpy as np

import otforce
from otforce import drivers

BEAM = [50.0, 50.0, 41.925]
PX = 0.2


def run_session(name, seed, release_at_s=None):
    """One session to its outcome (at most 8 s of world time), and 0.2 s on; the session
    summary, its events' kinds, the simulated world's own events, the largest force sent,
    the largest force after the outcome, and for each frame its exposure time and how far
    (in x, y) the bead then truly was from the beam. With release_at_s the laser lets the
    bead go then (the world's filter on), as when a trap loses its bead."""
    with drivers.SimWorld(name, clock=drivers.SimClock.MANUAL, seed=seed, beam_camera_um=BEAM,
                          pixel_size_um=PX) as world, \
            drivers.Stage(f"sim:?world={name}") as stage, \
            drivers.Camera(f"sim:?world={name}&fps=30") as camera, \
            drivers.Haptic(f"sim:?world={name}") as hand:
        assert world.trap() == 2
        low, high = stage.travel
        with otforce.Session(stage.position(), beam_camera_um=BEAM, pixel_size_um=PX,
                             travel_min_um=low, travel_max_um=high,
                             device_max_damping_N_s_per_mm=hand.limits["damping_N_s_per_mm"]) as s:
            for _ in range(3):
                frame, info = camera.grab_frame()
                s.frame(frame, info["exposure_time_s"])
            anchors = [k for k in s.spheres() if k.role == otforce.Role.ANCHOR]
            assert len(anchors) == 1
            s.set_binding(anchors[0].id, [180.0])  # from the left, where the bead starts
            with s.scene() as scene:
                site = scene.binding_sites()[0]
            world.set_goal(site)
            events, largest_N, after_N, seen, over_s = [], 0.0, 0.0, [], None
            next_frame_s = world.time_s + 1 / 30
            while world.time_s < 8.0 and (over_s is None or world.time_s < over_s + 0.2):
                world.advance(0.001)
                now = world.time_s
                if release_at_s is not None and now >= release_at_s and world.bead()[0]:
                    world.release()
                position, velocity, buttons = hand.read()
                out = s.tick(now, position, velocity, buttons=buttons, stage_measured_um=stage.position())
                hand.set_force(out.force_N)
                largest_N = max(largest_N, float(np.linalg.norm(out.force_N)))
                if over_s is not None:
                    after_N = max(after_N, float(np.linalg.norm(out.force_N)))
                stage.move(out.stage_target_um)
                world.show((drivers.SimScreen.ENGAGED if out.teleop_flags & otforce.TeleopFlag.ENGAGED else 0) |
                           (drivers.SimScreen.FAULT if out.teleop_flags & otforce.TeleopFlag.FAULTED else 0))
                if now >= next_frame_s:
                    frame, info = camera.grab_frame()
                    s.frame(frame, info["exposure_time_s"])
                    next_frame_s = info["exposure_time_s"] + 1 / 30
                    beam_on_slip = np.array(BEAM) - world.stage_um
                    seen.append((info["exposure_time_s"], np.linalg.norm((world.sphere(2)[0] - beam_on_slip)[:2])))
                events += s.events()
                if over_s is None and s.summary().outcome != otforce.SessionOutcome.RUNNING:
                    over_s = world.time_s
            s.finish()
            return s.summary(), [e.kind for e in events], world.events(), largest_N, after_N, seen


def test_the_session_binds_on_the_drivers_simulated_rig():
    summary, kinds, world_events, largest_N, after_N, _ = run_session("py-session-bind", seed=1)
    world_kinds = [e["kind"] for e in world_events]
    assert summary.outcome == otforce.SessionOutcome.BOUND and summary.valid
    assert otforce.EventKind.ENGAGED in kinds and otforce.EventKind.BOUND in kinds
    assert otforce.EventKind.ESCAPED not in kinds
    # The world agrees: the operator pressed, the bead bound and never escaped.
    assert drivers.SimEventKind.PRESSED in world_kinds and drivers.SimEventKind.BOUND in world_kinds
    assert drivers.SimEventKind.ESCAPED not in world_kinds
    assert summary.faulted_ticks == 0 and summary.frames_refused == 0
    assert 0 < largest_N <= 2.0 + 1e-12
    assert after_N == 0


def test_a_lost_bead_is_the_sessions_escape_within_two_frames():
    # The laser lets the bead go 1 s in, while the stage carries the coverslip on towards the
    # site; the session knows only the camera's frames.
    summary, kinds, world_events, largest_N, after_N, seen = run_session("py-session-escape", seed=2,
                                                                         release_at_s=1.0)
    released = [e for e in world_events if e["kind"] == drivers.SimEventKind.RELEASED]
    assert len(released) == 1
    assert summary.outcome == otforce.SessionOutcome.ESCAPED and summary.valid
    assert otforce.EventKind.ESCAPED in kinds and otforce.EventKind.BOUND not in kinds
    # Within two frames of the first frame that shows the bead off the beam.
    capture_um = otforce.Session([0, 0, 0], beam_camera_um=BEAM).options["trap_capture_um"]
    visible_s = next(t for t, d in seen if d > capture_um)
    assert released[0]["time_s"] <= visible_s <= summary.outcome_s <= visible_s + 2 / 30 + 0.002
    assert after_N == 0 and largest_N <= 2.0 + 1e-12
