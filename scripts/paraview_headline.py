"""Renders the headline case (cases/dambreak2fluid.toml) in ParaView, to PNG; run with pvpython
through scripts/paraview-headline, which starts a private Xvfb server when there is no display.

    scripts/paraview-headline OUTDIR [--name NAME] [--format xdmf|pvd] --times T [T ...]
                              [--out DIR] [--size WxH] [--pressure-range LO HI]

For every time T: DIR/paraview_tT_fluid.png (fluid A blue, B orange) and
DIR/paraview_tT_pressure.png (pressure, with its colour legend), both with the walls grey, the
particles as Point Gaussian splats of radius dx/2 (dx from the first frame's mass / density), a
fixed camera on the 4 m x 8 m tank, a white background and the frame's time. The frame shown is
the one nearest to T; a T outside the output's times (by more than half a frame interval) is an
error. Wall particles are those with kind = 1 if `kind` was written, else fluid < 0 (the solver
writes walls with fluid = -1). Exit 2 on bad input (missing directory or file, bad time).
"""
import argparse
import glob
import os
import sys


def fail(msg):
    print(f"paraview-headline: {msg}", file=sys.stderr)
    sys.exit(2)


def parse_args():
    p = argparse.ArgumentParser(prog="paraview-headline", description=__doc__.split("\n\n")[0])
    p.add_argument("outdir", help="the run's output directory")
    p.add_argument("--name", help="the output's NAME (default: the only NAME.xdmf / NAME.pvd there)")
    p.add_argument("--format", choices=["xdmf", "pvd"],
                   help="which output to read (default: the .xdmf if present, else the .pvd)")
    p.add_argument("--times", type=float, nargs="+", required=True, help="times to render (s)")
    p.add_argument("--out", default="out/pv", help="directory for the PNGs (default out/pv)")
    p.add_argument("--size", default="1200x900", help="image size WxH in pixels (default 1200x900)")
    p.add_argument("--pressure-range", type=float, nargs=2, metavar=("LO", "HI"),
                   help="pressure colour range in Pa (default: 0 to the largest 99th "
                        "percentile of the fluid pressure over the rendered frames, rounded up "
                        "to 1000 Pa)")
    a = p.parse_args()
    try:
        w, h = (int(x) for x in a.size.lower().split("x"))
        if w < 16 or h < 16:
            raise ValueError
    except ValueError:
        fail(f"--size {a.size}: expected WxH with W, H >= 16, e.g. 1200x900")
    a.width, a.height = w, h
    if a.pressure_range is not None and a.pressure_range[1] <= a.pressure_range[0]:
        fail(f"--pressure-range {a.pressure_range[0]} {a.pressure_range[1]}: HI must exceed LO")
    return a


def find_input(a):
    if not os.path.isdir(a.outdir):
        fail(f"{a.outdir}: no such directory")
    if a.name is None:
        names = sorted({os.path.splitext(os.path.basename(f))[0]
                        for f in glob.glob(os.path.join(a.outdir, "*.xdmf"))
                        + glob.glob(os.path.join(a.outdir, "*.pvd"))})
        if not names:
            fail(f"{a.outdir}: no NAME.xdmf or NAME.pvd in it")
        if len(names) > 1:
            fail(f"{a.outdir}: several outputs ({', '.join(names)}); choose one with --name")
        a.name = names[0]
    xdmf = os.path.join(a.outdir, a.name + ".xdmf")
    pvd = os.path.join(a.outdir, a.name + ".pvd")
    fmt = a.format or ("xdmf" if os.path.isfile(xdmf) else "pvd")
    path = xdmf if fmt == "xdmf" else pvd
    if not os.path.isfile(path):
        fail(f"{path}: no such file (--format {fmt})")
    return fmt, path


def first_block(data):
    if data.IsA("vtkCompositeDataSet"):
        it = data.NewIterator()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            obj = it.GetCurrentDataObject()
            if obj is not None and obj.GetNumberOfPoints() > 0:
                return obj
            it.GoToNextItem()
        return None
    return data


def main():
    a = parse_args()
    fmt, path = find_input(a)

    from paraview import servermanager
    from paraview import simple as pv
    from vtk.util.numpy_support import vtk_to_numpy

    reader = (pv.Xdmf3ReaderS(FileName=[path]) if fmt == "xdmf" else pv.PVDReader(FileName=path))
    steps = list(reader.TimestepValues) if reader.TimestepValues else []
    if not steps:
        fail(f"{path}: no time steps")
    spacing = (steps[-1] - steps[0]) / (len(steps) - 1) if len(steps) > 1 else 0.0
    frames = []
    for t in a.times:
        if t < steps[0] - 0.5 * spacing or t > steps[-1] + 0.5 * spacing:
            fail(f"--times {t:g}: outside the output's times {steps[0]:g} .. {steps[-1]:g} s ({path})")
        frames.append(min(steps, key=lambda s: abs(s - t)))

    # The arrays, the wall test and the particle spacing, from the first frame.
    reader.UpdatePipeline(steps[0])
    data = first_block(servermanager.Fetch(reader))
    if data is None:
        fail(f"{path}: the first frame has no points")
    pd = data.GetPointData()
    names = {pd.GetArrayName(k) for k in range(pd.GetNumberOfArrays())}
    for need in ("fluid", "pressure"):
        if need not in names:
            fail(f"{path}: no '{need}' array (arrays: {', '.join(sorted(names))})")
    wall_array = "kind" if "kind" in names else "fluid"
    if "mass" in names and "density" in names:
        import numpy as np
        m = vtk_to_numpy(pd.GetArray("mass"))
        rho = vtk_to_numpy(pd.GetArray("density"))
        f = vtk_to_numpy(pd.GetArray("fluid"))
        sel = (f >= 0) & (rho > 0)
        dx = float(np.median(np.sqrt(m[sel] / rho[sel]))) if sel.any() else 0.04
    else:
        dx = 0.04

    if a.pressure_range is None:
        import numpy as np
        top = 0.0
        for frame in frames:
            reader.UpdatePipeline(frame)
            d = first_block(servermanager.Fetch(reader))
            p = vtk_to_numpy(d.GetPointData().GetArray("pressure"))
            f = vtk_to_numpy(d.GetPointData().GetArray("fluid"))
            fl = p[f >= 0] if wall_array == "fluid" else \
                p[vtk_to_numpy(d.GetPointData().GetArray("kind")) == 0]
            if fl.size:
                top = max(top, float(np.percentile(fl, 99)))
        a.pressure_range = [0.0, max(1000.0, 1000.0 * np.ceil(top / 1000.0))]

    def threshold(lo, hi, array):
        th = pv.Threshold(Input=reader)
        th.Scalars = ["POINTS", array]
        th.LowerThreshold = lo
        th.UpperThreshold = hi
        th.ThresholdMethod = "Between"
        return th

    if wall_array == "kind":
        fluids, walls = threshold(-0.5, 0.5, "kind"), threshold(0.5, 1.5, "kind")
    else:
        fluids, walls = threshold(-0.5, 1e9, "fluid"), threshold(-1e9, -0.5, "fluid")

    view = pv.CreateView("RenderView")
    view.ViewSize = [a.width, a.height]
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.CameraParallelProjection = 1
    view.CameraPosition = [2.0, 4.0, 20.0]
    view.CameraFocalPoint = [2.0, 4.0, 0.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelScale = 4.35  # half the view height: y -0.1 .. 8 m with a margin

    def show(src):
        r = pv.Show(src, view)
        r.SetRepresentationType("Point Gaussian")
        r.GaussianRadius = 0.6 * dx
        r.ShaderPreset = "Plain circle"
        return r

    wall_rep = show(walls)
    wall_rep.ColorArrayName = ["POINTS", ""]
    wall_rep.AmbientColor = wall_rep.DiffuseColor = [0.6, 0.6, 0.6]
    fluid_rep = show(fluids)

    label = pv.Text(Text="")
    label_rep = pv.Show(label, view)
    label_rep.Color = [0.0, 0.0, 0.0]
    label_rep.FontSize = max(12, a.height // 36)
    label_rep.WindowLocation = "Upper Left Corner"

    fluid_lut = pv.GetColorTransferFunction("fluid")
    fluid_lut.InterpretValuesAsCategories = 1
    fluid_lut.Annotations = ["0", "A (1000 kg/m3)", "1", "B (2000 kg/m3)"]
    fluid_lut.IndexedColors = [0.23, 0.45, 0.80, 0.90, 0.50, 0.10]
    p_lut = pv.GetColorTransferFunction("pressure")
    p_lut.ApplyPreset("Viridis (matplotlib)", True)
    p_lut.RescaleTransferFunction(*a.pressure_range)
    p_lut.AutomaticRescaleRangeMode = "Never"

    def legend(lut, title):
        bar = pv.GetScalarBar(lut, view)
        bar.Title = title
        bar.ComponentTitle = ""
        bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]
        bar.TitleFontSize = bar.LabelFontSize = max(10, a.height // 50)
        bar.WindowLocation = "Any Location"
        bar.Position = [0.72, 0.3]
        bar.ScalarBarLength = 0.4
        if lut is p_lut:
            bar.AutomaticLabelFormat = 0
            bar.LabelFormat = "%-.0f"
            bar.RangeLabelFormat = "%-.0f"
        else:
            bar.TextPosition = "Ticks left/bottom, annotations right/top"
        bar.Visibility = 1
        return bar

    os.makedirs(a.out, exist_ok=True)
    for t, frame in zip(a.times, frames):
        view.ViewTime = frame
        label.Text = f"t = {frame:.2f} s"
        for field in ("fluid", "pressure"):
            pv.ColorBy(fluid_rep, ("POINTS", field))
            if field == "pressure":
                p_lut.AutomaticRescaleRangeMode = "Never"
                p_lut.RescaleTransferFunction(*a.pressure_range)
                pv.GetOpacityTransferFunction("pressure").RescaleTransferFunction(*a.pressure_range)
            lut, other = (fluid_lut, p_lut) if field == "fluid" else (p_lut, fluid_lut)
            pv.GetScalarBar(other, view).Visibility = 0
            fluid_rep.SetScalarBarVisibility(view, True)
            legend(lut, "fluid" if field == "fluid" else "pressure (Pa)")
            png = os.path.join(a.out, f"paraview_t{t:g}_{field}.png")
            pv.Render(view)
            pv.SaveScreenshot(png, view, ImageResolution=[a.width, a.height],
                              TransparentBackground=0)
            extra = (f", pressure {a.pressure_range[0]:g} .. {a.pressure_range[1]:g} Pa"
                     if field == "pressure" else "")
            print(f"{png}: t = {frame:.4f} s ({fmt}){extra}")

if __name__ == "__main__":
    main()
