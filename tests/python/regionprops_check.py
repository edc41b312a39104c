#!/usr/bin/env python3
"""scikit-image's regionprops on the rasters that tests/morphometry.rs writes.

Usage: regionprops_check.py SHAPES_JSON

SHAPES_JSON lists {"name", "file", "rows", "cols", "supersample"}: each file holds rows x cols
bytes (0 or 1, row-major), the binary image of a region's supersamples (row = the v sample
index, column = the u sample index). Prints one JSON object on stdout: the versions, and per
shape, in sample units (pixel units for contour_length): area, perimeter and perimeter_crofton (regionprops),
axis_major_length, axis_minor_length, eigvals (inertia_tensor_eigvals), feret_diameter_max,
solidity; and, for our perimeter (the marching-squares contour of the pixel coverage, the mean of
each supersample block, at level 0.5, a pixel of coverage exactly 0.5 counting as inside, a saddle
cell decided by its centre's mean), the total length of skimage.measure.find_contours on that
coverage with low values fully connected (contour_length_low: every saddle split as if its centre
were outside) and with high values fully connected (contour_length_high: as if inside), at level
0.5 - 1e-9 (find_contours counts a value as high when it exceeds the level: coverages are
multiples of 1/16, so this makes 0.5 high, as ours does), and the number of saddle cells whose
centre mean is >= 0.5 (saddles_inside) and < 0.5 (saddles_outside).

Exit status 3 (and a message on stderr) when numpy or scikit-image cannot be imported: the Rust
test then skips, unless CELLSPH_REQUIRE_PYTHON=1.

The interpreter, pinned (tests/python/requirements.txt):
    python3 -m venv .ci/venv && .ci/venv/bin/pip install -r tests/python/requirements.txt
"""

import json
import pathlib
import sys

try:
    import numpy as np
    import skimage
    from skimage.measure import find_contours, regionprops
except ImportError as e:  # the caller decides whether that is a skip or a failure
    print(f"missing: {e}", file=sys.stderr)
    sys.exit(3)


def measure(mask, ss):
    (p,) = regionprops(mask.astype(np.uint8))
    rows, cols = mask.shape
    cover = mask.reshape(rows // ss, ss, cols // ss, ss).mean(axis=(1, 3))
    lengths = {}
    for connected in ("low", "high"):
        total = 0.0
        for c in find_contours(cover, 0.5 - 1e-9, fully_connected=connected):
            d = np.diff(c, axis=0)
            total += float(np.hypot(d[:, 0], d[:, 1]).sum())
        lengths[connected] = total
    # the saddle cells: diagonal corners agree, neighbours differ
    inside = cover >= 0.5
    a, b, c, d = inside[:-1, :-1], inside[:-1, 1:], inside[1:, 1:], inside[1:, :-1]
    saddle = (a == c) & (b == d) & (a != b)
    centre = (cover[:-1, :-1] + cover[:-1, 1:] + cover[1:, 1:] + cover[1:, :-1]) / 4 >= 0.5
    l1, l2 = p.inertia_tensor_eigvals
    return {
        "area": float(p.area),
        "perimeter": float(p.perimeter),
        "perimeter_crofton": float(p.perimeter_crofton),
        "axis_major_length": float(p.axis_major_length),
        "axis_minor_length": float(p.axis_minor_length),
        "eigvals": [float(l1), float(l2)],
        "feret_diameter_max": float(p.feret_diameter_max),
        "solidity": float(p.solidity),
        "contour_length_low": lengths["low"],
        "contour_length_high": lengths["high"],
        "saddles_inside": int((saddle & centre).sum()),
        "saddles_outside": int((saddle & ~centre).sum()),
    }


def main(path):
    path = pathlib.Path(path)
    manifest = json.loads(path.read_text())
    out = {"skimage": skimage.__version__, "numpy": np.__version__, "shapes": {}}
    for s in manifest["shapes"]:
        raw = np.fromfile(path.parent / s["file"], dtype=np.uint8)
        mask = raw.reshape(s["rows"], s["cols"]).astype(bool)
        out["shapes"][s["name"]] = measure(mask, s["supersample"])
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])
