"""The drivers binding against the simulated devices and a recorded camera: open by URI,
read, move, grab as NumPy; device errors carry the drivers library's messages."""
import os
import time

import numpy as np
import pytest

import otforce
from otforce import drivers


def test_stage_moves_and_clamps():
    with drivers.Stage("sim:?travel_um=80", timeout_s=1.0) as stage:
        low, high = stage.travel
        assert np.array_equal(low, [0, 0, 0]) and np.array_equal(high, [80, 80, 80])
        sent, clamped = stage.move([10, 20, 95])
        assert np.array_equal(sent, [10, 20, 80]) and clamped == otforce.AxisBit.Z
        assert stage.fault == otforce.Status.OK
        assert stage.device_info == {}                # sim: says nothing about itself
        p = stage.position()
        assert p.shape == (3,) and np.all((p >= low) & (p <= high))
        stage.stream_start()
        stage.stream_target([5, 5, 5])
        deadline = time.monotonic() + 5.0          # the stream thread sends it soon
        while stage.stream_stats()["moves"] == 0 and time.monotonic() < deadline:
            time.sleep(0.001)
        stage.stream_stop()
        assert stage.stream_stats() == {"targets": 1, "moves": 1, "superseded": 0}
        with pytest.raises(otforce.OtfError) as e:
            stage.move([np.nan, 0, 0])
        assert e.value.status == otforce.Status.E_INVALID_ARG and "otf_stage_move" in str(e.value)
        with pytest.raises(otforce.OtfError) as e:
            stage.stream_target([1, 1, 1])            # the stream is stopped
        assert e.value.message
    with pytest.raises(ValueError, match="closed"):
        stage.position()


def test_haptic_reads_and_saturates():
    with drivers.Haptic("sim:?script=circle&radius_mm=20&period_s=1") as h:
        limits = h.limits
        assert limits["max_force_N"] == pytest.approx(3.3)
        pos, vel, buttons = h.read()
        assert np.linalg.norm(pos[:2]) == pytest.approx(20, rel=1e-3) and buttons == 0
        assert np.linalg.norm(vel[:2]) == pytest.approx(2 * np.pi * 20, rel=1e-3)
        sent = h.set_force([6.6, 0, 0])
        assert np.allclose(sent, [3.3, 0, 0])
        with pytest.raises(otforce.OtfError) as e:
            h.set_force([np.inf, 0, 0])
        assert e.value.status == otforce.Status.E_INVALID_ARG


def test_open_errors_carry_the_drivers_message():
    with pytest.raises(otforce.OtfError) as e:
        drivers.Stage("bogus:")
    assert e.value.status == otforce.Status.E_INVALID_ARG
    assert "unknown stage scheme" in e.value.message
    with pytest.raises(otforce.OtfError) as e:
        drivers.Haptic("sim:?script=spiral")
    assert e.value.status == otforce.Status.E_INVALID_ARG and "spiral" in e.value.message
    with pytest.raises(TypeError):
        drivers.Stage(b"sim:")


def write_pgm(path, image):
    h, w = image.shape
    path.write_bytes(b"P5\n%d %d\n255\n" % (w, h) + image.astype(np.uint8).tobytes())


def test_camera_grabs_numpy_frames(tmp_path):
    rng = np.random.default_rng(3)
    frames = [rng.integers(0, 256, size=(12, 20)).astype(np.uint8) for _ in range(3)]
    for k, f in enumerate(frames):
        write_pgm(tmp_path / f"frame_{k}.pgm", f)
    with drivers.Camera(f"file://{tmp_path}/frame_*.pgm?fps=10") as cam:
        assert cam.frame_size == (20, 12)
        for k, want in enumerate(frames):
            got, t = cam.grab()
            assert got.dtype == np.uint8 and got.shape == (12, 20)
            assert np.array_equal(got, want) and t == pytest.approx(k / 10)
        with pytest.raises(otforce.OtfError) as e:
            cam.grab()
        assert e.value.status == otforce.Status.E_END_OF_STREAM
        assert cam.fault == otforce.Status.OK       # the end of a recording is no fault
    with pytest.raises(otforce.OtfError) as e:
        drivers.Camera(f"file://{tmp_path}/nothing_*.png")
    assert e.value.message


def test_detector_sees_the_sim_beads_offset_over_rd():
    beam = np.array([50.0, 50.0, 41.925])
    with drivers.SimWorld("py-detector", clock=drivers.SimClock.MANUAL, beam_camera_um=beam) as world, \
            drivers.Detector("sim:?world=py-detector&noise_V=0&rd_um_per_V=0.25,0.5") as det:
        assert det.channels == ["x", "y"]
        assert det.channel_range(1) == (-10.0, 10.0)
        assert world.trap() == 2
        for _ in range(20):
            world.advance(0.005)
            volts, info = det.read()
            _, bead = world.bead()
            offset = bead - (beam - world.stage_um)
            assert volts.shape == (2,) and info["saturated"] == 0
            np.testing.assert_allclose(volts * [0.25, 0.5], offset[:2], atol=1e-9)
            np.testing.assert_allclose(drivers.detector_offset_um(volts, [0.25, 0.5]), offset[:2], atol=1e-9)
        assert abs(info["time_s"] - world.time_s) <= 0.0005
        with pytest.raises(otforce.OtfError) as e:
            det.channel_range(2)
        assert e.value.status == otforce.Status.E_INVALID_ARG and "channel 2 does not exist" in e.value.message
    np.testing.assert_allclose(drivers.detector_offset_um([1.0, 2.0], 0.5, zero_V=[0.5, 0.0]), [0.25, 1.0])
    with pytest.raises(otforce.OtfError) as e:
        drivers.detector_offset_um([1.0], 0.0)
    assert e.value.status == otforce.Status.E_INVALID_ARG and "rd_um_per_V[0]" in e.value.message


def test_detector_replays_a_trace_and_ends(tmp_path):
    trace = tmp_path / "trace.csv"
    trace.write_text("t_s,sum_V\n0,1.5\n0.001,-2.5\n")
    with drivers.Detector(f"replay:{trace}?pace=rows") as det:
        assert det.channels == ["sum"] and det.channel_range(0) == (-2.5, 1.5)
        assert det.read()[0].tolist() == [1.5]
        volts, info = det.read()
        assert volts.tolist() == [-2.5] and info["index"] == 1
        with pytest.raises(otforce.OtfError) as e:
            det.read()
        assert e.value.status == otforce.Status.E_END_OF_STREAM
        assert det.fault == otforce.Status.OK


FAKE_COMEDI = os.environ.get("OTFORCE_TEST_FAKE_COMEDI", "")


@pytest.mark.skipif(not FAKE_COMEDI, reason="the stand-in libcomedi is built by the C tests (ctest sets it)")
def test_detector_reads_comedi_through_the_stand_in_libcomedi():
    with drivers.Detector(f"comedi:///dev/comedi0?channels=1,0&range=1&lib={FAKE_COMEDI}") as det:
        assert det.channels == ["ai1", "ai0"]
        volts, info = det.read()
        np.testing.assert_allclose(volts, [0x9000 / 65535 * 10 - 5, 0x8000 / 65535 * 10 - 5], rtol=0, atol=1e-12)
        assert det.device_info["driver"] == "comedi_test"
    for uri, status, fragment in [
            ("comedi:///dev/comedi9", otforce.Status.E_INVALID_ARG, "cannot open /dev/comedi9"),
            ("comedi:///dev/comedi0?channels=3,3", otforce.Status.E_INVALID_ARG, "lists channel 3 twice"),
            ("comedi:///dev/comedi0?subdevice=1", otforce.Status.E_INVALID_ARG, "not an analog input")]:
        with pytest.raises(otforce.OtfError) as e:
            drivers.Detector(f"{uri}{'&' if '?' in uri else '?'}lib={FAKE_COMEDI}")
        assert e.value.status == status and fragment in e.value.message
