#!/usr/bin/env python3
"""Computes the guidance field over the coverslip around an anchor and its binding site,
and plots it (force magnitude and direction) with matplotlib when it is installed;
without matplotlib it writes the map as CSV instead.

    python3 force_map.py [--output force_map.png] [--grid 120]
"""
import argparse
import sys

import numpy as np

import otforce
from _plotting import pyplot_or_csv


def build_scene() -> otforce.Scene:
    """The paper's binding task: an anchor (3.69 um), the trapped sphere (3.5 um), two
    obstacle spheres and a nanowire between them and the site at 0 degrees."""
    s = otforce.Scene()
    s.add_sphere(1, otforce.Role.ANCHOR, [20, 20, 1.9], 1.845)
    s.add_sphere(2, otforce.Role.MOBILE, [36, 34, 1.9], 1.75)
    s.add_sphere(3, otforce.Role.OBSTACLE, [29, 27, 1.9], 1.8)
    s.add_sphere(4, otforce.Role.OBSTACLE, [33, 22, 1.9], 1.7)
    s.add_capsule(5, [24, 30, 1.9], [30, 34, 1.9], 0.4)
    s.set_trapped(2)
    s.set_pattern(1, [0.0, 180.0])
    s.select_site(0)
    s.commit()
    return s


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--output", default="force_map.png", help="PNG (or CSV without matplotlib)")
    ap.add_argument("--grid", type=int, default=120, help="points per side")
    args = ap.parse_args()
    if args.grid < 2:
        ap.error("--grid must be at least 2")

    with build_scene() as scene, otforce.Frames() as frames, \
            otforce.Guidance(scene, frames) as guidance:
        xs = np.linspace(10, 42, args.grid)
        ys = np.linspace(10, 40, args.grid)
        gx, gy = np.meshgrid(xs, ys)
        pts = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, 1.9)])
        forces, potentials = guidance.field_map(pts)
        magnitude = np.linalg.norm(forces, axis=1).reshape(gx.shape)
        plan = guidance.plan_path([36, 34, 1.9])
        site = scene.binding_sites()[0]

    print(f"grid {args.grid}x{args.grid}: |F| from {magnitude.min():.4g} to "
          f"{magnitude.max():.4g} N; plan {plan.outcome.name.lower()}, "
          f"{len(plan.points_um)} vertices, {plan.length_um:.2f} um")
    plt = pyplot_or_csv(args.output, "x_um,y_um,z_um,fx_N,fy_N,fz_N,potential_N_mm",
                        np.column_stack([pts, forces, potentials]))
    if plt is None:
        return 0
    fig, ax = plt.subplots(figsize=(7, 6))
    im = ax.pcolormesh(gx, gy, np.log10(magnitude + 1e-6), shading="auto", cmap="viridis")
    fig.colorbar(im, ax=ax, label="log10 |F| (N)")
    step = max(1, args.grid // 24)
    f2 = forces.reshape(gx.shape + (3,))
    ax.quiver(gx[::step, ::step], gy[::step, ::step], f2[::step, ::step, 0], f2[::step, ::step, 1],
              color="white", scale=None, width=0.003)
    ax.plot(plan.points_um[:, 0], plan.points_um[:, 1], "r-", lw=1.5, label="planned path")
    ax.plot(*site[:2], "r*", ms=12, label="binding site")
    ax.set_xlabel("x (um)")
    ax.set_ylabel("y (um)")
    ax.set_aspect("equal")
    ax.legend(loc="lower right")
    ax.set_title("Guidance field at z = 1.9 um (default gains)")
    fig.savefig(args.output, dpi=110, bbox_inches="tight")
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
