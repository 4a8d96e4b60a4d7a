"""Opens a run's output with ParaView's own readers (run with pvpython):

    pvpython check_case_paraview.py OUTDIR BASENAME

the .pvd with the VTK XML reader and the .xdmf with the Xdmf3 reader; for each checks that there
are as many time steps as frames on disk (at least two), that every step has points and one cell
per point, the expected arrays, no NaN, and that both readers agree on the point count.
"""
import glob
import math
import os
import sys

from paraview import servermanager
from paraview.simple import PVDReader, Xdmf3ReaderS
from vtk.util.numpy_support import vtk_to_numpy

outdir, base = sys.argv[1], sys.argv[2]
expected = {"velocity", "density", "pressure", "mass", "fluid"}
problems = []


def check(reader, label, nframes):
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    if len(times) != nframes or nframes < 2:
        problems.append(f"{label}: {len(times)} time steps, {nframes} frames on disk")
    counts = []
    for t in times:
        reader.UpdatePipeline(t)
        data = servermanager.Fetch(reader)
        if data.IsA("vtkCompositeDataSet"):
            it = data.NewIterator()
            it.InitTraversal()
            leaf = None
            while not it.IsDoneWithTraversal():
                obj = it.GetCurrentDataObject()
                if obj is not None and obj.GetNumberOfPoints() > 0:
                    leaf = obj
                    break
                it.GoToNextItem()
            if leaf is None:
                problems.append(f"{label} t={t}: no data block with points")
                continue
            data = leaf
        n = data.GetNumberOfPoints()
        counts.append(n)
        if n == 0:
            problems.append(f"{label} t={t}: no points")
        if data.GetNumberOfCells() != n:
            problems.append(f"{label} t={t}: {data.GetNumberOfCells()} cells for {n} points")
        pd = data.GetPointData()
        names = {pd.GetArrayName(k) for k in range(pd.GetNumberOfArrays())}
        if not expected <= names:
            problems.append(f"{label} t={t}: arrays {sorted(names)} lack {sorted(expected - names)}")
        for k in range(pd.GetNumberOfArrays()):
            a = vtk_to_numpy(pd.GetArray(k)).copy()
            if a.dtype.kind == "f" and not all(math.isfinite(float(x)) for x in a.ravel()):
                problems.append(f"{label} t={t}: NaN in {pd.GetArrayName(k)}")
        if data.GetPoints() is None:
            problems.append(f"{label} t={t}: no points array")
            continue
        pts = vtk_to_numpy(data.GetPoints().GetData()).copy()
        if not all(math.isfinite(float(x)) for x in pts.ravel()):
            problems.append(f"{label} t={t}: NaN in the points")
    return counts


nvtp = len(glob.glob(os.path.join(outdir, base + "_*.vtp")))
nh5 = len(glob.glob(os.path.join(outdir, base + "_*.h5")))
c1 = check(PVDReader(FileName=os.path.join(outdir, base + ".pvd")), "pvd", nvtp)
c2 = check(Xdmf3ReaderS(FileName=[os.path.join(outdir, base + ".xdmf")]), "xdmf", nh5)
if c1 != c2:
    problems.append(f"point counts differ: pvd {c1[:3]}..., xdmf {c2[:3]}...")
print(f"{base}: {nvtp} VTK frames, {nh5} HDF5 frames, {c1[0] if c1 else 0} points")
if problems:
    print("FAILED:\n  " + "\n  ".join(problems))
    sys.exit(1)
