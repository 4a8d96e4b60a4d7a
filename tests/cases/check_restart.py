#!/usr/bin/python3
"""Whole-program tests of checkpoints, restarts and stopping (docs/restart.md).

    check_restart.py MODE --run MLSPH_RUN --case CASE.toml --out DIR

MODE is one of
  bitwise  an uninterrupted run, a run stopped after a checkpoint (--max-steps, so it went on
           past the checkpoint and left later frames and CSV rows behind) and restarted, and a
           run stopped by SIGTERM and restarted: the restarted runs' frames (every HDF5 dataset
           and attribute, every .vtp byte), .pvd, .xdmf and CSV must be identical to the
           uninterrupted run's, and the summary's counters too.
  kill     SIGINT gives exit 4 and a checkpoint; SIGKILL after a few frames leaves every frame
           listed in the .pvd / .xdmf complete and readable, and only listed files complete.
  failure  a run whose dt collapses (time.min_dt just below the early dt) exits 3, never writes
           NaN, keeps the state at the start of the failing step as a checkpoint and as the last
           frame; a restart from that checkpoint fails again in the same step with the same
           message.
  bad      damaged, foreign and inconsistent checkpoints are refused with exit 2 and a message
           naming the file and the problem; the run's directory is left untouched.
Needs numpy and h5py (scripts/setup).
"""
import argparse
import glob
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import h5py
import numpy as np

NAME = "dambreak2fluid"
COARSE = ["--set", "particles.spacing=0.08", "--set", "output.interval=0.05"]
END = 0.3


class Failure(Exception):
    pass


def check(cond, msg):
    if not cond:
        raise Failure(msg)


def run(args, cmd, **kw):
    # One thread: the results do not depend on it (Solver.SameBitsOnOneAndTwoThreads), and on a
    # loaded machine a second OpenMP thread only waits.
    p = subprocess.run([args.run] + cmd + ["--threads", "1"], capture_output=True, text=True, timeout=kw.pop("timeout", 300), **kw)
    return p


def run_ok(args, cmd, code=0):
    p = run(args, cmd)
    check(p.returncode == code,
          f"{' '.join(cmd)}: exit {p.returncode}, expected {code}\nstdout:\n{p.stdout}\nstderr:\n{p.stderr}")
    return p


def ckpt_path(d):
    return os.path.join(d, NAME + ".checkpoint.h5")


def frames_of_xdmf(d):
    root = ET.parse(os.path.join(d, NAME + ".xdmf")).getroot()
    out = []
    for g in root.iter("Grid"):
        if g.get("GridType") == "Uniform":
            t = float(g.find("Time").get("Value"))
            item = g.find("Geometry/DataItem").text.strip()
            out.append((t, item.split(":")[0]))
    return out


def frames_of_pvd(d):
    root = ET.parse(os.path.join(d, NAME + ".pvd")).getroot()
    return [(float(e.get("timestep")), e.get("file")) for e in root.iter("DataSet")]


def same_h5(a, b, where):
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        check(dict(fa.attrs) == dict(fb.attrs), f"{where}: root attributes differ")
        names = []
        fa.visit(names.append)
        other = []
        fb.visit(other.append)
        check(names == other, f"{where}: objects differ: {names} vs {other}")
        for n in names:
            if isinstance(fa[n], h5py.Dataset):
                x, y = fa[n][()], fb[n][()]
                check(x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(),
                      f"{where}: dataset {n} differs")


def compare_runs(ref, other, what):
    """Frames, collections and CSV of `other` must be those of `ref`, bit for bit."""
    fr, fo = frames_of_xdmf(ref), frames_of_xdmf(other)
    check(fr == fo, f"{what}: .xdmf frame lists differ:\n{fr}\n{fo}")
    check(len(fr) >= 5, f"{what}: only {len(fr)} frames")
    for t, f in fr:
        same_h5(os.path.join(ref, f), os.path.join(other, f), f"{what}: {f}")
    for ext in (".pvd", ".xdmf", "_globals.csv"):
        a = open(os.path.join(ref, NAME + ext), "rb").read()
        b = open(os.path.join(other, NAME + ext), "rb").read()
        check(a == b, f"{what}: {NAME}{ext} differs")
    for t, f in frames_of_pvd(ref):
        a = open(os.path.join(ref, f), "rb").read()
        b = open(os.path.join(other, f), "rb").read()
        check(a == b, f"{what}: {f} differs")
    sa = json.load(open(os.path.join(ref, NAME + "_summary.json")))
    sb = json.load(open(os.path.join(other, NAME + "_summary.json")))
    for k in sa:
        if k in ("wall_seconds", "particle_steps_per_second", "threads", "checkpoint",
                 "memory_bytes", "memory_bytes_total"):  # capacities, not state
            continue
        if k == "settings":  # the case's values; a restart may change the [checkpoint] keys
            a, b = ({t: v for t, v in s[k].items() if t != "checkpoint"} for s in (sa, sb))
            check(a == b, f"{what}: summary settings: {a} vs {b}")
            continue
        check(sa[k] == sb[k], f"{what}: summary {k}: {sa[k]} vs {sb[k]}")
    leftovers = glob.glob(os.path.join(other, ".*.tmp"))
    check(not leftovers, f"{what}: temporary files left: {leftovers}")


def csv_rows(d):
    with open(os.path.join(d, NAME + "_globals.csv"), "rb") as f:
        return f.read().count(b"\n") - 1


def wait_for(path, proc, timeout=120):
    t0 = time.time()
    while not os.path.exists(path):
        check(proc.poll() is None, f"the run ended (exit {proc.returncode}) before {path} appeared")
        check(time.time() - t0 < timeout, f"{path} did not appear within {timeout} s")
        time.sleep(0.02)


def mode_bitwise(args):
    out = args.out
    shutil.rmtree(out, ignore_errors=True)
    ref, stop, sig = (os.path.join(out, x) for x in ("reference", "stopped", "signalled"))
    base = [args.case] + COARSE + ["--set", f"time.end={END}", "-q"]
    # Checkpoints off in the reference: writing them must not change the run.
    run_ok(args, base + ["-o", ref, "--set", "checkpoint.every_seconds=0"])
    check(not os.path.exists(ckpt_path(ref)), "a checkpoint was written with checkpoints off")

    # Stopped by --max-steps after its last checkpoint: later frames and rows are left behind.
    run_ok(args, base + ["-o", stop, "--set", "checkpoint.every_steps=150", "--max-steps", "400"])
    with h5py.File(ckpt_path(stop), "r") as f:
        step = int(f.attrs["step"])
        check(step == 300, f"checkpoint at step {step}, expected 300")
        check(f.attrs["reason"] == "periodic", f"reason {f.attrs['reason']}")
        ck_rows = int(f["output"].attrs["csv_rows"])
        ck_frames = len(f["output/frame_times"])
    check(csv_rows(stop) > ck_rows, "the stopped run wrote no CSV rows after its checkpoint")
    check(len(frames_of_xdmf(stop)) > ck_frames, "the stopped run wrote no frame after its checkpoint")
    p = run_ok(args, ["--restart", ckpt_path(stop), "--progress", "none"])
    check(f"step {step}," in p.stdout, f"the restart does not report step {step}:\n{p.stdout}")
    compare_runs(ref, stop, "restart after --max-steps")

    # SIGTERM in the middle of a longer run; the restart shortens it to the reference's end.
    proc = subprocess.Popen([args.run] + [args.case] + COARSE +
                            ["--set", "time.end=2", "-o", sig, "-q", "--threads", "1"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for(os.path.join(sig, NAME + "_000002.h5"), proc)
    proc.send_signal(signal.SIGTERM)
    so, se = proc.communicate(timeout=120)
    check(proc.returncode == 4, f"SIGTERM: exit {proc.returncode}, expected 4\n{se}")
    check("--restart" in se, f"SIGTERM: no restart hint in\n{se}")
    with h5py.File(ckpt_path(sig), "r") as f:
        check(f.attrs["reason"] == "signal", f"reason {f.attrs['reason']}")
        t = float(f.attrs["time"])
    check(0.1 <= t < END, f"SIGTERM: checkpoint at t = {t}, the test needs 0.1 <= t < {END}")
    s = json.load(open(os.path.join(sig, NAME + "_summary.json")))
    check(s["exit_code"] == 4 and s["frames"] == len(frames_of_xdmf(sig)), f"summary {s}")
    run_ok(args, ["--restart", ckpt_path(sig), "--set", f"time.end={END}", "-q"])
    compare_runs(ref, sig, "restart after SIGTERM")


def check_vtp(path):
    data = open(path, "rb").read()
    head, sep, rest = data.partition(b'<AppendedData encoding="raw">')
    check(sep, f"{path}: no appended data")
    root = ET.fromstring(head + b"</VTKFile>")
    raw = rest[rest.index(b"_") + 1:]
    for arr in root.iter("DataArray"):
        off = int(arr.get("offset"))
        n = int.from_bytes(raw[off:off + 8], "little")
        check(off + 8 + n <= len(raw), f"{path}: array {arr.get('Name')} is cut off")
    check(data.rstrip().endswith(b"</VTKFile>"), f"{path}: incomplete")


def check_complete_series(d):
    pvd, xdmf = frames_of_pvd(d), frames_of_xdmf(d)
    for t, f in pvd:
        check_vtp(os.path.join(d, f))
    xroot = ET.parse(os.path.join(d, NAME + ".xdmf")).getroot()
    for g in xroot.iter("Grid"):
        if g.get("GridType") != "Uniform":
            continue
        for item in g.iter("DataItem"):
            file, ds = item.text.strip().split(":")
            dims = tuple(int(x) for x in item.get("Dimensions").split())
            with h5py.File(os.path.join(d, file), "r") as f:
                a = f[ds][()]
                check(a.shape == dims, f"{file}:{ds} has shape {a.shape}, the .xdmf says {dims}")
                check(np.all(np.isfinite(a)), f"{file}:{ds} holds NaN or Inf")
    # Frames renamed into place but not yet listed (killed between the two renames) are
    # complete too.
    for f in glob.glob(os.path.join(d, NAME + "_[0-9]*.vtp")):
        check_vtp(f)
    for f in glob.glob(os.path.join(d, NAME + "_[0-9]*.h5")):
        with h5py.File(f, "r") as h:
            n = h["points"].shape[0]
            for k in h["fields"]:
                check(h["fields"][k].shape[0] == n, f"{f}: fields/{k} has the wrong length")
    lines = open(os.path.join(d, NAME + "_globals.csv"), "rb").read().split(b"\n")
    check(lines[-1] == b"", "the CSV ends in a partial line")
    ncol = lines[0].count(b",")
    check(all(l.count(b",") == ncol for l in lines[1:-1]), "a CSV row is incomplete")
    return pvd, xdmf


def mode_kill(args):
    out = args.out
    shutil.rmtree(out, ignore_errors=True)
    cmd = [args.run, args.case] + COARSE + ["--set", "time.end=2", "-q", "--threads", "1"]
    # SIGINT: like SIGTERM, a checkpoint and exit 4.
    d = os.path.join(out, "sigint")
    proc = subprocess.Popen(cmd + ["-o", d], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    wait_for(os.path.join(d, NAME + "_000001.h5"), proc)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=120)
    check(proc.returncode == 4, f"SIGINT: exit {proc.returncode}, expected 4")
    with h5py.File(ckpt_path(d), "r") as f:
        check(f.attrs["reason"] == "signal", "SIGINT: checkpoint not written by the signal")
    check_complete_series(d)

    # SIGKILL, a few times at different moments of the frame cycle.
    for k, delay in enumerate((0.0, 0.037, 0.071)):
        d = os.path.join(out, f"sigkill{k}")
        proc = subprocess.Popen(cmd + ["-o", d, "--set", "output.interval=0.01"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        wait_for(os.path.join(d, NAME + "_000003.h5"), proc)
        time.sleep(delay)
        proc.kill()
        proc.communicate(timeout=60)
        check(proc.returncode == -signal.SIGKILL, f"not killed: exit {proc.returncode}")
        pvd, xdmf = check_complete_series(d)
        check(len(pvd) >= 3 and len(xdmf) >= 3, f"only {len(pvd)} / {len(xdmf)} frames listed")
        check([t for t, _ in pvd] == [t for t, _ in xdmf][:len(pvd)] or
              [t for t, _ in xdmf] == [t for t, _ in pvd][:len(xdmf)],
              "the .pvd and .xdmf disagree on the frame times")


def mode_failure(args):
    out = args.out
    shutil.rmtree(out, ignore_errors=True)
    d = os.path.join(out, "collapse")
    # dt falls from 4.1e-4 s below 4.0e-4 s at about t = 0.13 s (after three frames).
    p = run_ok(args, [args.case] + COARSE + ["--set", f"time.end={END}", "--set",
                                             "time.min_dt=4.0e-4", "-o", d, "-q"], code=3)
    check("time step collapsed" in p.stderr, f"no diagnosis:\n{p.stderr}")
    s = json.load(open(os.path.join(d, NAME + "_summary.json")))
    check(s["exit_code"] == 3 and s["last_good_frame"] is True, f"summary {s}")
    lg = os.path.join(d, NAME + ".last_good.h5")
    check(os.path.samefile(s["last_good_checkpoint"], lg), f"summary {s}")
    with h5py.File(lg, "r") as f:
        check(f.attrs["reason"] == "last good state", f"reason {f.attrs['reason']}")
        check(int(f.attrs["step"]) == s["last_good_step"] and s["last_good_step"] > 0,
              f"last good step {f.attrs['step']} vs summary {s['last_good_step']}")
        for k in ("position", "velocity", "density", "pressure"):
            check(np.all(np.isfinite(f["particles/" + k][()])), f"last good {k} not finite")
        t_good = float(f.attrs["time"])
    check(t_good == s["last_good_time"], "last good time")
    pvd, xdmf = check_complete_series(d)  # also: no NaN in any frame
    check(len(xdmf) >= 3, f"only {len(xdmf)} frames before the collapse")
    with h5py.File(os.path.join(d, xdmf[-1][1]), "r") as f:
        check(float(f.attrs["time"]) == t_good and int(f.attrs["step"]) == s["last_good_step"],
              "the last frame is not the last good state")
    err = [l for l in p.stderr.splitlines() if "time step collapsed" in l][0]
    # The saved state is exactly the start of the failing step: rerunning it fails the same way.
    p2 = run_ok(args, ["--restart", lg, "-q"], code=3)
    err2 = [l for l in p2.stderr.splitlines() if "time step collapsed" in l]
    check(err2 and err2[0] == err, f"the restart failed differently:\n{err}\n{err2}")


def digest(d):
    h = {}
    for f in sorted(os.listdir(d)):
        p = os.path.join(d, f)
        if os.path.isfile(p) and not f.startswith("bad_"):
            h[f] = hashlib.sha256(open(p, "rb").read()).hexdigest()
    return h


def mode_bad(args):
    out = args.out
    shutil.rmtree(out, ignore_errors=True)
    d = os.path.join(out, "good")
    run_ok(args, [args.case] + COARSE + ["--set", f"time.end={END}", "--set", "checkpoint.every_steps=10",
                                         "--max-steps", "25", "-o", d, "-q"])
    good = ckpt_path(d)
    before = digest(d)

    def bad(name, edit):
        path = os.path.join(d, "bad_" + name + ".h5")
        shutil.copy(good, path)
        if edit:
            edit(path)
        return path

    def truncate(p):
        data = open(p, "rb").read()
        open(p, "wb").write(data[: len(data) // 2])

    def version(p):
        with h5py.File(p, "r+") as f:
            f.attrs["format_version"] = 99

    def text(p):
        with open(p, "w") as f:
            f.write("time,dt\n0,0\n")

    def drop(path):
        def e(p):
            with h5py.File(p, "r+") as f:
                del f[path]
        return e

    def drop_attr(group, name):
        def e(p):
            with h5py.File(p, "r+") as f:
                del f[group].attrs[name]
        return e

    def other_case(p):
        with h5py.File(p, "r+") as f:
            t = f["case/text"][()].decode()
            del f["case/text"]
            f["case/text"] = t.replace("max = [1.0, 2.0]", "max = [1.0, 1.5]")

    def flip(p):
        with h5py.File(p, "r") as f:
            info = f["particles/position"].id.get_chunk_info(0)
        with open(p, "r+b") as f:
            f.seek(info.byte_offset + info.size // 2)
            b = f.read(1)
            f.seek(info.byte_offset + info.size // 2)
            f.write(bytes([b[0] ^ 0xFF]))

    cases = [
        ("truncated", bad("truncated", truncate), [], "truncated or damaged"),
        ("version", bad("version", version), [], "format version 99"),
        ("not_hdf5", bad("not_hdf5", text), [], "not an HDF5 file"),
        ("no_density", bad("no_density", drop("particles/density")), [],
         "missing dataset '/particles/density'"),
        ("no_reference", bad("no_reference", drop("solver/rebuild_reference")), [],
         "missing dataset '/solver/rebuild_reference'"),
        ("no_case", bad("no_case", drop("case")), [], "missing dataset '/case/text'"),
        ("no_sort_counter", bad("no_sort_counter", drop_attr("solver", "rebuilds_since_sort")), [],
         "missing attribute 'rebuilds_since_sort' of '/solver'"),
        ("flipped_byte", bad("flipped_byte", flip), [], "damaged"),
        ("stored_case_changed", bad("stored_case_changed", other_case), [], "particles, the scene"),
        ("missing", os.path.join(d, "bad_no_such_file.h5"), [], "no such file"),
        ("another_case_file", good, ["cases/hydrostatic.toml"], "written for another case"),
        ("other_overrides", good, [args.case, "--set", "particles.spacing=0.08"],
         "was written with --set particles.spacing=0.08 --set output.interval=0.05"),
        ("changed_key", good, ["--set", "particles.spacing=0.1"], "cannot change the case"),
        ("end_before", good, ["--set", "time.end=0.001"], "not before time.end"),
    ]
    src = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    problems = []
    for name, path, extra, expect in cases:
        extra = [os.path.join(src, x) if x.startswith("cases/") else x for x in extra]
        p = run(args, ["--restart", path, "-q"] + extra, timeout=60)
        if p.returncode != 2:
            problems.append(f"{name}: exit {p.returncode}, expected 2\n{p.stderr}")
        elif expect not in p.stderr or path not in p.stderr:
            problems.append(f"{name}: message lacks '{expect}' or the file name:\n{p.stderr}")
        else:
            print(f"{name}: {p.stderr.strip()}")
    check(not problems, "\n".join(problems))
    check(digest(d) == before, "a refused restart changed the run's directory")


def main():
    global NAME, COARSE, END
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["bitwise", "kill", "failure", "bad"])
    ap.add_argument("--run", required=True)
    ap.add_argument("--case", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--coarse", nargs="*", metavar="KEY=VALUE",
                    help="the coarse overrides instead of the headline case's (bitwise mode: the "
                    "run must take more than 400 steps to --end)")
    ap.add_argument("--end", type=float, default=END)
    a = ap.parse_args()
    NAME = os.path.splitext(os.path.basename(a.case))[0]
    if a.coarse is not None:
        COARSE = [x for kv in a.coarse for x in ("--set", kv)]
    END = a.end
    try:
        {"bitwise": mode_bitwise, "kill": mode_kill, "failure": mode_failure, "bad": mode_bad}[a.mode](a)
    except Failure as e:
        print(f"FAIL: {e}")
        return 1
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
