#!/usr/bin/env python3
"""What the wall-fluid LJ coupling can pull the wall inwards with (docs/model.md 0.9 item 1).

Reads one frame of a single cell (wall and fluid positions, as `harness query ... --format csv`
writes them: columns kind, x_m, y_m, z_m), moves every fluid particle rigidly inwards by delta
(the fluid pulling away from its wall), and prints the net radial LJ force on the wall per unit
wall area [kPa] for each delta: positive pulls the wall in, negative pushes it out. The LJ form is
src/model/forces/lj_form.rs's, f(r) = f0 [(r0/r)^12 - (r0/r)^n2] / r^2 along x_ab, with the
repulsion strength inside r0 and the attraction's from r0 to the cut-off (src/model/forces/
lj_wall_fluid.rs). Standard library only.

    harness simulate --out runs            # then, with frames = ["end"] in a manifest, or:
    harness query runs/<exp> --sql "SELECT kind, x_m, y_m, z_m FROM frames WHERE frame = 0" \
        --format csv --output frame.csv
    python3 bench/attraction_pull.py frame.csv --r0 6.44e-6
"""

import argparse
import collections
import csv
import math


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("frame_csv")
    ap.add_argument("--r0", type=float, required=True, help="wall-fluid r_0 [m] (run.json's r0_m)")
    ap.add_argument("--attraction", type=float, default=1e-11, help="f_0^a [N m] (Table 1)")
    ap.add_argument("--repulsion", type=float, default=5e-12, help="f_0^r [N m] (Table 1)")
    ap.add_argument("--n2", type=int, default=6, help="second LJ exponent (lj-n2)")
    ap.add_argument("--cutoff", type=float, default=2.0, help="attraction cut-off [r_0]")
    ap.add_argument("--deltas-um", default="0,0.5,1,1.5,2,2.5,3,4,5,6,8")
    a = ap.parse_args()
    rows = list(csv.DictReader(open(a.frame_csv)))
    pos = lambda r: tuple(float(r[k]) for k in ("x_m", "y_m", "z_m"))
    wall = [pos(r) for r in rows if r["kind"] == "wall"]
    fluid = [pos(r) for r in rows if r["kind"] == "fluid"]
    if not wall or not fluid:
        raise SystemExit(f"{a.frame_csv}: needs wall and fluid rows")
    c = tuple(sum(p[i] for p in wall) / len(wall) for i in range(3))
    area = 4 * math.pi * (sum(math.dist(p, c) for p in wall) / len(wall)) ** 2
    rc = a.cutoff * a.r0
    print(f"{len(wall)} wall, {len(fluid)} fluid particles; wall area {area:.4e} m^2")
    print("delta [um]  inward pull [kPa]")
    for d in (float(x) * 1e-6 for x in a.deltas_um.split(",")):
        moved = []
        for p in fluid:
            r = math.dist(p, c)
            s = max(r - d, 0.0) / r
            moved.append(tuple(c[i] + (p[i] - c[i]) * s for i in range(3)))
        grid = collections.defaultdict(list)
        for j, p in enumerate(moved):
            grid[tuple(math.floor(x / rc) for x in p)].append(j)
        outward = 0.0
        for p in wall:
            k = tuple(math.floor(x / rc) for x in p)
            rn = math.dist(p, c)
            n = [(p[i] - c[i]) / rn for i in range(3)]
            for off in ((i, j, l) for i in (-1, 0, 1) for j in (-1, 0, 1) for l in (-1, 0, 1)):
                for q in grid.get(tuple(k[i] + off[i] for i in range(3)), ()):
                    x = [p[i] - moved[q][i] for i in range(3)]
                    r = math.sqrt(sum(v * v for v in x))
                    if r >= rc:
                        continue
                    f0 = a.repulsion if r < a.r0 else a.attraction
                    s = a.r0 / r
                    scalar = f0 * (s**12 - s**a.n2) / (r * r)
                    outward += scalar * sum(x[i] * n[i] for i in range(3))
        print(f"{d * 1e6:10.2f}  {-outward / area / 1e3:10.1f}")


if __name__ == "__main__":
    main()
