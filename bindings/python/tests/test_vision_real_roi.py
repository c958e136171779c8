"""The region-of-interest detection that roi+CAMERA runs at 1 kHz (single_sphere=1: the bead
followed from frame to frame), on another group's real frames: a trapped bead with a
bacterium attached, 40 bright-field frames, against the track its authors published
(Bead_Tracker; tests/data/real/README.md). The simulated camera is our own renderer; this is
the outside check of the same path."""
from pathlib import Path

import numpy as np
from PIL import Image  # python3-pil, which python3-matplotlib brings (tools/setup)

from otforce.vision import Vision

REAL = Path(__file__).resolve().parents[3] / "tests" / "data" / "real"


def test_the_roi_path_follows_a_real_trapped_bead_as_its_authors_tracked_it():
    rows = (REAL / "trapped_bead_track.tsv").read_text().splitlines()[1:]
    # Bead_Tracker writes MATLAB's 1-based pixel coordinates.
    truth = np.array([[float(r.split("\t")[1]) - 1, float(r.split("\t")[2]) - 1] for r in rows])
    stack = Image.open(REAL / "trapped_bead_40.tif")
    assert stack.n_frames == len(truth) == 40
    cx, cy = truth[0]
    errors = []
    with Vision() as vision:
        for k in range(stack.n_frames):
            stack.seek(k)
            frame = np.array(stack.convert("L"), dtype=np.uint8)
            found = vision.detect_roi(frame, x=int(cx) - 48, y=int(cy) - 48, width=96, height=96, single_sphere=1)
            assert found, f"frame {k}: no bead in the region"
            bead = min(found, key=lambda s: (s.x_px - cx) ** 2 + (s.y_px - cy) ** 2)
            errors.append((bead.x_px - truth[k][0], bead.y_px - truth[k][1]))
    errors = np.array(errors)
    offset = errors.mean(axis=0)
    about = np.sqrt(((errors - offset) ** 2).sum(axis=1).mean())
    motion = np.sqrt(((truth - truth.mean(axis=0)) ** 2).sum(axis=1).mean())
    # Measured: a constant (-0.90, -0.56) px between the two centre definitions (their circle
    # fitted to the thresholded bead, our ring profile), 0.175 px about it, where the bead
    # moved 2.14 px rms; the full-frame detection gives (-0.92, -0.54) and 0.15 px.
    assert np.hypot(*offset) < 1.5, offset
    assert about < 0.3, (about, motion)
