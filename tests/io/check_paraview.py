"""Opens the sample output of write_sample_output with ParaView's own readers and checks it.

Usage: pvpython check_paraview.py <dir> <basename>:<points>:<dim> [...]

For each series, both the .pvd (VTK XML reader) and the .xdmf (Xdmf3 reader) must give 3 time
steps at t = 0, 0.125, 0.25, and at each: the expected number of points and of (vertex) cells,
the expected point-array names, no NaN/Inf, the known values written by write_sample_output
(id = 0..n-1, pressure = 1000 f + id, tag = id % 7, z = 0 in 2D), and identical arrays from the
two readers. Nothing is rendered, so no display is needed. Exits 1 on any mismatch.
"""
import sys

import numpy as np
from paraview import servermanager
from paraview import simple
from vtkmodules.util.numpy_support import vtk_to_numpy

EXPECTED_TIMES = [0.0, 0.125, 0.25]
EXPECTED_ARRAYS = {"velocity", "density", "pressure", "mass", "volume", "fluid", "kind", "id",
                   "tag"}
errors = []


def error(msg):
    print("FAIL:", msg)
    errors.append(msg)


def leaves(data):
    """The non-composite datasets inside `data` (itself if it is not composite)."""
    if data is None:
        return []
    if data.IsA("vtkCompositeDataSet"):
        out = []
        it = data.NewIterator()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            out.append(it.GetCurrentDataObject())
            it.GoToNextItem()
        return out
    return [data]


def snapshot(reader, t):
    """Points and point arrays (numpy) of `reader` at time t."""
    reader.UpdatePipeline(t)
    blocks = leaves(servermanager.Fetch(reader))
    if len(blocks) != 1:
        raise RuntimeError("expected one dataset, got %d" % len(blocks))
    ds = blocks[0]
    # Copies: vtk_to_numpy aliases VTK memory that the next Fetch may free or reuse.
    pts = (np.array(vtk_to_numpy(ds.GetPoints().GetData()), copy=True) if ds.GetPoints()
           else np.zeros((0, 3)))
    pd = ds.GetPointData()
    arrays = {pd.GetArrayName(i): np.array(vtk_to_numpy(pd.GetArray(i)), copy=True)
              for i in range(pd.GetNumberOfArrays())}
    return ds.GetNumberOfPoints(), ds.GetNumberOfCells(), pts, arrays


def check_series(label, reader, n, dim):
    times = list(reader.TimestepValues) if reader.TimestepValues is not None else []
    if len(times) != len(EXPECTED_TIMES) or not np.allclose(times, EXPECTED_TIMES, rtol=0,
                                                            atol=1e-15):
        error("%s: time steps %s, expected %s" % (label, times, EXPECTED_TIMES))
        return None
    frames = []
    for f, t in enumerate(times):
        npts, ncells, pts, arrays = snapshot(reader, t)
        where = "%s at t=%g" % (label, t)
        if npts != n:
            error("%s: %d points, expected %d" % (where, npts, n))
        if ncells != n:
            error("%s: %d cells, expected %d (one vertex per point)" % (where, ncells, n))
        names = set(arrays)
        if names != EXPECTED_ARRAYS:
            error("%s: arrays %s, expected %s" % (where, sorted(names), sorted(EXPECTED_ARRAYS)))
        for name, a in list(arrays.items()) + [("points", pts)]:
            if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
                error("%s: non-finite values in %s" % (where, name))
        if pts.shape != (n, 3):
            error("%s: points shape %s" % (where, pts.shape))
        elif dim == 2 and np.any(pts[:, 2] != 0.0):
            error("%s: 2D points with z != 0" % where)
        ids = arrays.get("id")
        if ids is not None and len(ids) == n:
            if not np.array_equal(ids, np.arange(n)):
                error("%s: id is not 0..n-1" % where)
            if "pressure" in arrays and not np.array_equal(arrays["pressure"], 1000.0 * f + ids):
                error("%s: pressure != 1000 f + id" % where)
            if "tag" in arrays and not np.array_equal(arrays["tag"], ids % 7):
                error("%s: tag != id %% 7" % where)
        if "velocity" in arrays and arrays["velocity"].shape != (n, 3):
            error("%s: velocity shape %s" % (where, arrays["velocity"].shape))
        frames.append((pts, arrays))
    return frames


def xdmf_reader(path):
    # Both Xdmf3ReaderS and Xdmf3ReaderT read this temporal collection in ParaView 5.11.
    return simple.Xdmf3ReaderS(registrationName="xdmf", FileName=[path])


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    directory = sys.argv[1]
    for spec in sys.argv[2:]:
        base, n, dim = spec.split(":")
        n, dim = int(n), int(dim)
        pvd = simple.PVDReader(registrationName="pvd_" + base,
                               FileName="%s/%s.pvd" % (directory, base))
        a = check_series(base + ".pvd", pvd, n, dim)
        xdmf = xdmf_reader("%s/%s.xdmf" % (directory, base))
        b = check_series(base + ".xdmf", xdmf, n, dim)
        if a is not None and b is not None:
            for f, ((pa, aa), (pb, ab)) in enumerate(zip(a, b)):
                if not np.array_equal(pa, pb):
                    error("%s frame %d: points differ between .pvd and .xdmf" % (base, f))
                for name in EXPECTED_ARRAYS & set(aa) & set(ab):
                    if not np.array_equal(aa[name], ab[name]):
                        error("%s frame %d: array %s differs between .pvd and .xdmf"
                              % (base, f, name))
        simple.Delete(pvd)
        simple.Delete(xdmf)
        print("%s: checked .pvd and .xdmf (%d points, dim %d)" % (base, n, dim))
    if errors:
        print("%d failure(s)" % len(errors))
        return 1
    print("OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
