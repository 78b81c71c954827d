#!/usr/bin/env python3
"""The positioning uncertainty over a slice of the workspace cube, as a map.

    python3 examples/slice_uncertainty.py [--config FILE] [--axis z] [--at MM] [--grid N] [--out slice.png]

For every point of an N x N grid on the plane (default: the horizontal plane through the cube's
centre), the largest standard uncertainty sqrt(lambda_max(U_y)) [um] -- the radius of the
1-sigma ellipsoid along its worst direction -- through the batch kernels, then a filled contour
map with the worst point marked. Needs numpy and matplotlib (Debian: python3-numpy,
python3-matplotlib); runs headless with MPLBACKEND=Agg.
"""
import argparse
import sys

import numpy as np

import tricept


def slice_points(machine, axis, at, n):
    centre, side = machine.workspace_cube
    k = "xyz".index(axis)
    a, b = [i for i in range(3) if i != k]
    u = np.linspace(centre[a] - side / 2, centre[a] + side / 2, n)
    v = np.linspace(centre[b] - side / 2, centre[b] + side / 2, n)
    U, V = np.meshgrid(u, v)
    Q = np.empty((n * n, 3))
    Q[:, a], Q[:, b], Q[:, k] = U.ravel(), V.ravel(), centre[k] if at is None else at
    return Q, U, V, a, b, k


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", help="a config file (default: the paper's machine)")
    p.add_argument("--axis", choices="xyz", default="z", help="the axis normal to the slice")
    p.add_argument("--at", type=float, help="the slice's coordinate on that axis [mm] (default: the cube's centre)")
    p.add_argument("--grid", type=int, default=121, help="points per side")
    p.add_argument("--out", default="slice.png", help="the image (PNG, SVG or PDF by its extension)")
    args = p.parse_args(argv)
    if args.grid < 2:
        p.error("--grid: at least 2")
    m = tricept.Machine.from_yaml(args.config) if args.config else tricept.Machine.paper()
    if m.workspace_cube is None:
        p.error(f"{m.source}: the config has no workspace.cube")
    Q, U, V, a, b, k = slice_points(m, args.axis, args.at, args.grid)
    # Out-of-stroke points keep the model's extrapolated values: only points with status ok count.
    r = m.uncertainty(Q, nan_for_failed=True)
    good = r.status == tricept.Status.ok
    lam = (1e3 * r.largest_standard_uncertainty).reshape(U.shape)  # um, NaN where not ok
    worst = np.nanargmax(lam)

    import matplotlib
    import matplotlib.pyplot as plt
    names = "xyz"
    fig, ax = plt.subplots(figsize=(6.4, 5.2), layout="constrained")
    levels = np.linspace(np.nanmin(lam), np.nanmax(lam), 21)
    cs = ax.contourf(U, V, lam, levels=levels, cmap="viridis")
    ax.contour(U, V, lam, levels=levels[::4], colors="white", linewidths=0.5)
    ax.plot(U.ravel()[worst], V.ravel()[worst], "r+", markersize=12, label=f"worst: {lam.ravel()[worst]:.3f} um")
    out = ~good.reshape(U.shape)
    if out.any():
        ax.contourf(U, V, out, levels=[0.5, 1.5], colors="none", hatches=["//"])
    ax.set_xlabel(f"Q{names[a]} [mm]")
    ax.set_ylabel(f"Q{names[b]} [mm]")
    ax.set_aspect("equal")
    ax.legend(loc="upper right")
    ax.set_title(f"sqrt(lambda_max(U_y)) at Q{names[k]} = {Q[0, k]:g} mm\n{m.source}", fontsize=9)
    fig.colorbar(cs, ax=ax, label="largest standard uncertainty [um]", format="%.3f")
    fig.savefig(args.out, dpi=120)
    print(f"{args.out}: {args.grid}x{args.grid} points, largest standard uncertainty "
          f"{np.nanmin(lam):.4f} .. {np.nanmax(lam):.4f} um, worst at "
          f"({Q[worst, 0]:.3f}, {Q[worst, 1]:.3f}, {Q[worst, 2]:.3f}) mm; "
          f"{int((r.status == tricept.Status.out_of_stroke).sum())} points out of stroke, "
          f"{int((~good).sum() - (r.status == tricept.Status.out_of_stroke).sum())} without a pose (left out)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
