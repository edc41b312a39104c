"""Checks what `harness export --vtk` wrote with VTK's own XML reader (the `vtk` package) and
the .pvd collection with Python's XML parser, against what tests/export_vtk.rs read from
frames.parquet (EXPECT.json). meshio cannot be the reader: it has no VTK PolyData (.vtp) reader.

    python vtk_check.py EXPECT.json

EXPECT.json: {"runs": [{"dir", "cells", "n_wall_per_cell", "arrays": {name: components},
"fluid_only": [name], "frames": [{"file", "t_s", "n_wall", "n_fluid", "cell": [per point],
"first": [x, y, z], "last": [x, y, z]}]}]}. Prints one line per problem and exits 1, or
"vtk_check: ok ..." and exits 0.
"""

import json
import math
import os
import sys
import xml.etree.ElementTree as ET

from vtkmodules.vtkCommonCore import vtkCommand, vtkIdList
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

problems = []


def problem(where, what):
    problems.append(f"{where}: {what}")


class Errors:
    """Collects the reader's error events (VTK reports them instead of raising)."""

    def __init__(self):
        self.messages = []

    def __call__(self, obj, event, message=None):
        self.messages.append(str(message))


def cell_points(cells):
    """The point ids of every cell of a vtkCellArray."""
    ids = vtkIdList()
    out = []
    cells.InitTraversal()
    while cells.GetNextCell(ids):
        out.append([ids.GetId(k) for k in range(ids.GetNumberOfIds())])
    return out


def check_frame(path, run, frame):
    errors = Errors()
    reader = vtkXMLPolyDataReader()
    reader.AddObserver(vtkCommand.ErrorEvent, errors)
    reader.SetFileName(path)
    reader.Update()
    if errors.messages or reader.GetErrorCode() != 0:
        problem(path, f"the reader failed: {errors.messages} (error code {reader.GetErrorCode()})")
        return
    pd = reader.GetOutput()
    nw, nf = frame["n_wall"], frame["n_fluid"]
    n = nw + nf
    if pd.GetNumberOfPoints() != n:
        problem(path, f"{pd.GetNumberOfPoints()} points, not wall + fluid = {nw} + {nf}")
        return

    # the wall: a closed triangulated sphere per cell, 2 n_wall - 4 triangles, over its points
    per_cell = run["n_wall_per_cell"]
    want = run["cells"] * (2 * per_cell - 4)
    polys = cell_points(pd.GetPolys())
    if len(polys) != want:
        problem(path, f"{len(polys)} triangles, not {run['cells']} x (2 x {per_cell} - 4) = {want}")
    if any(len(p) != 3 for p in polys):
        problem(path, "a polygon is not a triangle")
    directed = {}
    for p in polys:
        cells = {i // per_cell for i in p}
        if any(i >= nw for i in p) or len(cells) != 1:
            problem(path, f"triangle {p} is not within one cell's wall particles")
            break
        for k in range(len(p)):
            e = (p[k], p[(k + 1) % len(p)])
            directed[e] = directed.get(e, 0) + 1
    # closed and consistently oriented: every edge once each way
    bad = [e for e, c in directed.items() if c != 1 or directed.get((e[1], e[0])) != 1]
    if bad:
        problem(path, f"{len(bad)} edges not shared by exactly two triangles, e.g. {bad[0]}")

    # the fluid: one vertex per fluid point
    verts = cell_points(pd.GetVerts())
    if sorted(v[0] for v in verts if len(v) == 1) != list(range(nw, n)) or len(verts) != nf:
        problem(path, f"{len(verts)} vertex cells, not one for each of the {nf} fluid points")
    if pd.GetNumberOfLines() != 0 or pd.GetNumberOfStrips() != 0:
        problem(path, "lines or strips")

    # the points and their data
    for which, k in (("first", 0), ("last", n - 1)):
        if list(pd.GetPoint(k)) != frame[which]:
            problem(path, f"point {k} is {pd.GetPoint(k)}, frames.parquet has {frame[which]}")
    data = pd.GetPointData()
    names = sorted(data.GetArrayName(i) for i in range(data.GetNumberOfArrays()))
    if names != sorted(run["arrays"]):
        problem(path, f"point data {names}, expected {sorted(run['arrays'])}")
    for name, components in run["arrays"].items():
        a = data.GetArray(name)
        if a is None:
            continue
        if a.GetNumberOfTuples() != n or a.GetNumberOfComponents() != components:
            problem(
                path,
                f"`{name}`: {a.GetNumberOfTuples()} x {a.GetNumberOfComponents()}, "
                f"not {n} x {components}",
            )
            continue
        values = [a.GetTuple(k) for k in range(n)]
        if name == "kind" and [v[0] for v in values] != [0.0] * nw + [1.0] * nf:
            problem(path, "`kind` is not 0 on the wall and 1 on the fluid")
        if name == "cell" and [int(v[0]) for v in values] != frame["cell"]:
            problem(path, "`cell` is not the cells of frames.parquet")
        if name in run["fluid_only"]:
            if not all(math.isnan(x) for v in values[:nw] for x in v):
                problem(path, f"`{name}` is not NaN on the wall")
            if not all(math.isfinite(x) for v in values[nw:] for x in v):
                problem(path, f"`{name}` is not finite on the fluid")


def check_run(run):
    pvd = os.path.join(run["dir"], "frames.pvd")
    try:
        root = ET.parse(pvd).getroot()
    except (OSError, ET.ParseError) as e:
        problem(pvd, f"does not parse: {e}")
        return 0
    if root.get("type") != "Collection":
        problem(pvd, f"type {root.get('type')!r}, not Collection")
    sets = root.findall("./Collection/DataSet")
    times = [float(d.get("timestep")) for d in sets]
    files = [d.get("file") for d in sets]
    if times != [f["t_s"] for f in run["frames"]]:
        problem(pvd, f"times {times}, frames.parquet has {[f['t_s'] for f in run['frames']]}")
    if files != [f["file"] for f in run["frames"]]:
        problem(pvd, f"files {files}, expected {[f['file'] for f in run['frames']]}")
    for frame in run["frames"]:
        check_frame(os.path.join(run["dir"], frame["file"]), run, frame)
    return len(run["frames"])


def main():
    with open(sys.argv[1]) as f:
        expect = json.load(f)
    files = sum(check_run(run) for run in expect["runs"])
    for p in problems:
        print(p)
    if problems:
        sys.exit(1)
    print(f"vtk_check: ok, {len(expect['runs'])} runs, {files} frame files")


if __name__ == "__main__":
    main()
