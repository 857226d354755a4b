#!/usr/bin/python3
"""The settled bed of zhangSpoutedBed for a static bed height H_b (used by ./makeBed).

    bed.py count  HB            how many beads to pour for H_b (printed)
    bed.py box    HB            the random fill's box above the cone, "(x y z) (x y z)"
    bed.py cut    HB POUR OUT   keeps the beads of the settled pour POUR (a particles.vtp.series)
                                whose tops lie at or below H_b, writes them to OUT (x y z d)

The bed's cross-section at height z is the cone's w(z) = 45 mm + 2 z tan(30 deg) wide (paper Table 1)
and 36 mm thick. The pour puts in 1.3 times the beads of a packing of solid fraction 0.6 up to
H_b, so that the cut at H_b leaves a flat bed of that height whatever the packing turns out to be.
"""

import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import vtp_particles  # noqa: E402

D = 0.006                                   # bead diameter, m (paper Table 1)
BOTTOM, WIDTH, THICKNESS = 0.045, 0.21, 0.036
CONE = (WIDTH - BOTTOM) / 2 / math.tan(math.radians(30))   # 0.142894 m
SPEED_SETTLED = 0.05                        # m/s: the pour must be at rest before the cut


def bed_volume(hb):
    """Volume of the column up to hb, m3."""
    cone = min(hb, CONE)
    area = BOTTOM * cone + math.tan(math.radians(30)) * cone ** 2 + WIDTH * max(hb - CONE, 0)
    return area * THICKNESS


def count(hb):
    return int(math.ceil(1.3 * 0.6 * bed_volume(hb) / (math.pi / 6 * D ** 3)))


def box(hb):
    """Above the cone's middle 120 mm (so that most beads fall into the cone rather than onto
    its inclined walls), at a solid fraction of 0.25 (the random fill jams near 0.3 - 0.38) and at
    least 6 d tall."""
    margin = 0.6 * D
    low_x, high_x = WIDTH / 2 - 0.06, WIDTH / 2 + 0.06
    area = (high_x - low_x) * (THICKNESS - 2 * margin)
    height = max(count(hb) * math.pi / 6 * D ** 3 / 0.25 / area, 6 * D)
    low = max(CONE, hb) + D
    return (f"({low_x:g} {margin:g} {low:g}) "
            f"({high_x:g} {THICKNESS - margin:g} {low + height + D:g})")


def cut(hb, series, out):
    time, frame = list(vtp_particles.read_series(series))[-1]
    points, diameter = frame["Points"], frame["diameter"]
    keep = points[:, 2] + diameter / 2 <= hb
    if keep.sum() == 0 or keep.sum() == len(keep):
        sys.exit(f"{series}: {keep.sum()} of {len(keep)} beads lie below H_b = {hb} m; "
                 "the pour must overfill the bed")
    # Only the beads kept must be at rest: one still rolling down an inclined wall above H_b
    # is cut off with the rest of the overfill.
    speed = np.linalg.norm(frame["velocity"][keep], axis=1)
    if speed.max() > SPEED_SETTLED:
        sys.exit(f"{series}: the bed below H_b is not at rest at t = {time} s (max speed "
                 f"{speed.max():.3f} m/s > {SPEED_SETTLED}): run it longer (makeBed -pourTime)")
    with open(out, "w") as handle:
        handle.write(f"# zhangSpoutedBed: {keep.sum()} beads of a pour settled to t = {time} s, "
                     f"tops at or below H_b = {hb} m\n# x y z d (m)\n")
        for (x, y, z), d in zip(points[keep], diameter[keep]):
            handle.write(f"{x:.9e} {y:.9e} {z:.9e} {d:.9e}\n")
    top = (points[keep, 2] + diameter[keep] / 2).max()
    solid = (np.pi / 6 * diameter[keep] ** 3).sum() / bed_volume(hb)
    print(f"{keep.sum()} beads, top of the bed {top * 1000:.1f} mm, "
          f"mean solid fraction below H_b {solid:.3f}")


if __name__ == "__main__":
    try:
        command, hb = sys.argv[1], float(sys.argv[2])
        if not 0 < hb < 1.2:
            raise ValueError
    except (IndexError, ValueError):
        sys.exit(__doc__)
    if command == "count":
        print(count(hb))
    elif command == "box":
        print(box(hb))
    elif command == "cut" and len(sys.argv) == 5:
        cut(hb, sys.argv[3], sys.argv[4])
    else:
        sys.exit(__doc__)
