#!/usr/bin/python3
"""The mesh solver's grid as ParaView ImageData: a real VTK reader reads
snapshots/field_*.vti, with the potential, the field and the electrodes' field;
under a lid at +10 kV over a grounded floor the external field is -V/d along z,
and the charged PC-rich bed makes the grid potential negative around it. With
insulating sides the mesh solves in free space and writes its grid over the
charges' reach only."""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import Checks  # noqa: E402
from vtk_python import vtk, vtk_to_numpy  # noqa: E402  (python3-vtk9's or ParaView's)

exe, scenario = sys.argv[1], sys.argv[2]
check = Checks()


with tempfile.TemporaryDirectory() as out:
    subprocess.run([exe, "run", scenario, "--out", out, "--quiet",
                    "--set", 'species.0.mass="1 g"', "--set", 'species.1.mass="3 g"',
                    "--set", "container.size=[0.025, 0.025, 0.05]", "--set", "simulation.duration=0.002",
                    "--set", "placement.settle=0.001", "--set", 'field.solver="mesh"', "--set", "field.update_interval=20",
                    "--set", 'species.1.initial_charge="-20 pC"',
                    "--set", "output.snapshot_every=0.001", "--set", "output.series_every=0.001"], check=True)
    files = sorted(f for f in os.listdir(os.path.join(out, "snapshots")) if f.startswith("field_"))
    # every 1 ms of 2667 steps of 0.75 us: steps 0, 1333, 2666, and the final state at step 2667
    check(len(files) == 4, f"4 field snapshots ({len(files)})")
    check(open(os.path.join(out, "field.pvd")).read().count("<DataSet") == 4, "field.pvd lists them")
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(os.path.join(out, "snapshots", files[0]))
    r.Update()
    img = r.GetOutput()
    dims = img.GetDimensions()
    check(min(dims) > 3, f"a 3D grid {dims}")
    pd = img.GetPointData()
    phi = vtk_to_numpy(pd.GetArray("potential"))
    ext = vtk_to_numpy(pd.GetArray("external_field"))
    fld = vtk_to_numpy(pd.GetArray("field"))
    check(len(phi) == dims[0] * dims[1] * dims[2] and fld.shape[1] == 3, "potential and field on every node")
    check(abs(ext[0][2] / (-1e4 / 0.05) - 1) < 1e-12, f"external field {ext[0][2]:.6g} V/m = -V/d")
    check(phi.min() < 0 and abs(phi.min()) > 10 * abs(phi.max()), f"the negative bed: potential from {phi.min():.3g} to {phi.max():.3g} V")

# Insulating side walls and an open top over the grounded floor: the mesh solves in free
# space, and its grid is written over the charges' reach only (the box and a stencil's
# margin), not over the empty half of its doubled axes.
with tempfile.TemporaryDirectory() as out:
    box = [0.025, 0.025, 0.05]
    subprocess.run([exe, "run", os.path.join(os.path.dirname(scenario), "scenario.toml"), "--out", out, "--quiet",
                    "--set", 'species.0.mass="1 g"', "--set", 'species.1.mass="3 g"',
                    "--set", f"container.size={box}", "--set", 'container.side_electrical="insulating"',
                    "--set", "simulation.duration=0.001", "--set", "placement.settle=0.001",
                    "--set", 'field.solver="mesh"', "--set", 'species.1.initial_charge="-20 pC"',
                    "--set", "output.snapshot_every=0.001", "--set", "output.series_every=0.001"], check=True)
    files = sorted(f for f in os.listdir(os.path.join(out, "snapshots")) if f.startswith("field_"))
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(os.path.join(out, "snapshots", files[-1]))
    r.Update()
    img = r.GetOutput()
    lo, hi = img.GetBounds()[0::2], img.GetBounds()[1::2]
    h = img.GetSpacing()[0]
    side = [hi[k] - lo[k] for k in range(3)]
    check(all(box[k] < side[k] < box[k] + 18 * h for k in (0, 1)),
          f"free space: the grid spans {side[0]:.4g} x {side[1]:.4g} m over the {box[0]} m box ({h:.3g} m spacing)")
    # (the grid moves with the vibrating floor: up to 0.6 mm)
    check(abs(lo[2] - h) < 6e-4 and 1.1 * box[2] <= hi[2] < 1.1 * box[2] + 10 * h + 6e-4,
          f"free space: z from one node above the grounded floor ({lo[2]:.3g} m) to {hi[2]:.4g} m")
    phi = vtk_to_numpy(img.GetPointData().GetArray("potential"))
    check(phi.min() < 0 and abs(phi.min()) > 10 * abs(phi.max()), f"free space: the negative bed, potential from {phi.min():.3g} to {phi.max():.3g} V")
check.finish()
