"""Shared machinery of scripts/validate: running mlsph-run, reading its output, small numerics,
and what the case modules share in runs() and analyse() (the MLS-variant runs, table columns
and rows, checks and targets, figures).

A run is one mlsph-run of a case file with --set overrides, in its own directory under the
validation output. A finished run (summary with exit code 0, or 3 = stopped itself) with the
same command is reused unless --force is given, so a subset or a report can be redone cheaply.
"""
import glob
import hashlib
import json
import math
import os
import shlex
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
# The reference-data folder: scripts/validate --data DIR, else $MLSPH_REFERENCE_DATA, else
# ../shared/data beside the repository (where CI and the developers have it).
DATA = os.environ.get("MLSPH_REFERENCE_DATA") or os.path.normpath(
    os.path.join(ROOT, "..", "shared", "data"))


class Options:
    """What the command line chose (filled by scripts/validate)."""
    quick = False
    force = False
    threads = 1
    nice = 10
    binary = os.path.join(ROOT, "build", "release", "bin", "mlsph-run")
    out = None  # validation output directory
    budget = 0.0  # runs estimated above this many particle-steps are skipped (0: none)


OPT = Options()


def log(msg):
    print(f"[validate] {msg}", flush=True)


class Run:
    """One mlsph-run: case file, overrides, and what the analysis needs to know about it."""

    def __init__(self, case, label, case_file, sets=(), **meta):
        self.case = case
        self.label = label
        self.case_file = case_file
        self.sets = list(sets)
        self.meta = meta
        self.dir = os.path.join(OPT.out, case, label)

    def command(self):
        cmd = [OPT.binary, os.path.join(ROOT, self.case_file), "-o", self.dir,
               "--progress", "lines", "-q"]
        if OPT.threads:
            cmd += ["--threads", str(OPT.threads)]
        for s in self.sets:
            cmd += ["--set", s]
        return cmd

    @property
    def name(self):
        return os.path.splitext(os.path.basename(self.case_file))[0]

    def summary_path(self):
        return os.path.join(self.dir, self.name + "_summary.json")

    def done(self):
        try:
            with open(os.path.join(self.dir, "command.json")) as f:
                old = json.load(f)
            old.pop("commit", None)
            key = self.key()
            if "case_sha1" not in old:  # recorded before the case file's hash was kept:
                key.pop("case_sha1")      # valid only if the case file is older than the run
                if os.path.getmtime(os.path.join(ROOT, self.case_file)) > os.path.getmtime(
                        os.path.join(self.dir, "command.json")):
                    return False
            same = old == key
            return same and self.summary()["exit_code"] in (0, 3)
        except (OSError, ValueError, KeyError):
            return False

    def key(self):
        # Threads and the binary path do not change the result (same bits on 1 and N threads).
        # The case file's content counts too: an edited case file is a different run.
        with open(os.path.join(ROOT, self.case_file), "rb") as f:
            sha = hashlib.sha1(f.read()).hexdigest()
        return {"case_file": self.case_file, "sets": self.sets, "case_sha1": sha}

    def execute(self):
        if self.done() and not OPT.force:
            log(f"{self.case}/{self.label}: reusing the finished run in {self.dir}")
            return
        os.makedirs(self.dir, exist_ok=True)
        for f in glob.glob(os.path.join(self.dir, "*")):
            if os.path.isfile(f):
                os.remove(f)
        cmd = self.command()
        # Written first: a run whose parent dies still counts once its summary is written.
        rec = dict(self.key())
        try:  # which source the run came from (not part of its identity); for the report
            rec["commit"] = subprocess.check_output(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                                                    text=True).strip()
        except (OSError, subprocess.CalledProcessError):
            pass
        with open(os.path.join(self.dir, "command.json"), "w") as f:
            json.dump(rec, f)
        if OPT.nice:
            cmd = ["nice", "-n", str(OPT.nice)] + cmd
        log(f"{self.case}/{self.label}: {' '.join(shlex.quote(c) for c in cmd)}")
        t0 = time.time()
        with open(os.path.join(self.dir, "run.log"), "w") as lf:
            rc = subprocess.call(cmd, stdout=lf, stderr=subprocess.STDOUT)
        log(f"{self.case}/{self.label}: exit {rc} after {time.time() - t0:.0f} s")
        if rc == 2 or not os.path.exists(self.summary_path()):
            with open(os.path.join(self.dir, "run.log")) as lf:
                sys.stderr.write(lf.read()[-3000:])
            raise RuntimeError(f"{self.case}/{self.label}: mlsph-run failed with exit code {rc}")

    def cost(self):
        """Estimated particle-steps of the run, from mlsph-run --dry-run (particles of every
        kind times the estimated steps at the first time step)."""
        cmd = [c for c in self.command() if c != "-q"] + ["--dry-run"]  # quiet hides the counts
        out = subprocess.run(cmd, capture_output=True, text=True).stdout
        n, steps = 0, 0
        for ln in out.splitlines():
            w = ln.split()
            if "particles" in w and (w[0] in ("fluid", "walls")):
                n += int(w[w.index("particles") - 1])
            if "estimated" in w and "steps" in w:
                steps = float(w[w.index("steps") + 1])
        return n * steps

    def output(self):
        """The run's output, read afresh: an mlsph.Run (python/mlsph, docs/output.md)."""
        if os.path.join(ROOT, "python") not in sys.path:
            sys.path.insert(0, os.path.join(ROOT, "python"))
        import mlsph  # here, not at the top: numpy and h5py only when output is read
        return mlsph.load(self.dir, name=self.name)

    def summary(self):
        return self.output().summary

    def csv(self):
        """The run's time series as a dict of numpy arrays, one per column."""
        return self.output().series

    def frames(self):
        """(time, path) of every HDF5 frame, in time order."""
        return sorted((f.time, f.path) for f in self.output().frames)

    def frame_at(self, t):
        """The HDF5 frame nearest to time t, as (time, dict of arrays: points, fields...)."""
        fr = sorted(self.output().frames, key=lambda f: (f.time, f.path))
        if not fr:
            raise RuntimeError(f"{self.dir}: no HDF5 frames")
        f = min(fr, key=lambda x: abs(x.time - t))
        return f.time, f.read()

    def ok(self):
        s = self.summary()
        return s["exit_code"] == 0

    def reached(self):
        return self.summary()["simulated_time"]


def observed_order(e_coarse, e_fine, ratio=2.0):
    """Order p from two errors at spacings differing by `ratio`: e ~ dx^p."""
    if not (e_coarse > 0 and e_fine > 0):
        return float("nan")
    return math.log(e_coarse / e_fine) / math.log(ratio)


# scripts/validate's exit code when a case could not be checked for want of its reference data
# (and nothing failed): ctest's SKIP_RETURN_CODE on the validation tests, which are then reported
# as skipped, not passed.
EXIT_MISSING_DATA = 77


class MissingReferenceData(Exception):
    """A reference-data file is not in DATA; the message names it, the folder and the option."""


def missing_reference(name):
    """The MissingReferenceData for the file `name` of DATA if it is missing, else None."""
    path = os.path.join(DATA, name)
    if os.path.isfile(path):
        return None
    return MissingReferenceData(
        f"the reference data {path} is missing: point --data DIR (or MLSPH_REFERENCE_DATA) at "
        f"the folder holding {name}")


def read_reference(name):
    """A CSV of the reference-data folder DATA (lines starting with # skipped) as a dict of
    arrays; a missing file raises MissingReferenceData (scripts/validate then exits with
    EXIT_MISSING_DATA)."""
    path = os.path.join(DATA, name)
    if (e := missing_reference(name)) is not None:
        raise e
    with open(path) as f:
        lines = [ln for ln in f if not ln.startswith("#") and ln.strip()]
    head = lines[0].strip().split(",")
    body = np.array([[float(v) for v in ln.strip().split(",")] for ln in lines[1:]])
    # the path as the report shows it: relative to the repository, no machine's absolute path
    return {h: body[:, i] for i, h in enumerate(head)}, os.path.relpath(path, ROOT)


def variants():
    """The four MLS variants of the comparison table: (label, weighting, derivative)."""
    return [("W-full", "W", "full"), ("W-diffuse", "W", "diffuse"),
            ("WV-full", "WV", "full"), ("WV-diffuse", "WV", "diffuse")]


def variant_sets(weighting, derivative):
    return [f"particles.mls_weighting={weighting}", f"particles.mls_derivative={derivative}"]


def fmt(v, digits=3):
    if v is None:
        return "—"
    if isinstance(v, str):
        return v
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if not math.isfinite(v):
        return "n/a"
    if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
        return f"{v:.{digits - 1}e}"
    return f"{v:.{digits}g}"


def pct(v):
    return "n/a" if v is None or not math.isfinite(v) else f"{100 * v:.2f} %"


def plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as p
    return p


# ---- what the case modules share in runs() and analyse() ----

def variant_runs(case, label, case_file, sets, **meta):
    """The MLS variants other than W-full (the case file's) of the run `label`: one Run each,
    labelled LABEL-VARIANT, with the variant's overrides after `sets` and meta variant=VARIANT."""
    return [Run(case, f"{label}-{lab}", case_file, sets + variant_sets(w, d), **meta, variant=lab)
            for lab, w, d in variants()[1:]]


def corrections_per_step(run, until=None):
    """Wall corrections (the push-out, docs/formulation.md, Sec. 6) per step: over the whole run
    from its summary, or up to the time `until` [s] from its CSV rows."""
    if until is None:
        s = run.summary()
        return s["wall_corrections"] / max(s["steps"], 1)
    c = run.csv()
    k = int(np.searchsorted(c["time"], until, side="right")) - 1
    return float(c["wall_corrections"][k]) / max(float(c["step"][k]), 1.0)


def run_status(s):
    """The 'run' column of a table, from a run's summary: ok, or the exit code it stopped with."""
    return "ok" if s["exit_code"] == 0 else f"exit {s['exit_code']}"


def wall_time(s):
    """The 'wall time [s]' column of a table, from a run's summary."""
    return fmt(s["wall_seconds"], 3)


def variant_rows(runs, key, cells):
    """The rows of a table of variants, one per run: [variant, meta[key], *cells(run), run
    status, wall time]."""
    rows = []
    for r in runs:
        s = r.summary()
        rows.append([r.meta["variant"], fmt(r.meta[key])] + list(cells(r))
                    + [run_status(s), wall_time(s)])
    return rows


def order_rows(errs, pairs, ratio):
    """The rows of an observed-order table: for each pair (a, b) of resolutions, ["a / b", the
    observed order of each error], where errs[a] is an error or a tuple of errors and
    ratio(a, b) the ratio of the two spacings (coarse over fine)."""
    rows = []
    for a, b in pairs:
        ea, eb = errs[a], errs[b]
        if not isinstance(ea, tuple):
            ea, eb = (ea,), (eb,)
        rows.append([f"{a:g} / {b:g}"]
                    + [fmt(observed_order(x, y, ratio(a, b))) for x, y in zip(ea, eb)])
    return rows


def check(what, value, limit, ok=None):
    """A check of analyse(): passes if ok, which defaults to value < limit."""
    return dict(what=what, value=value, limit=limit, ok=value < limit if ok is None else ok)


def target_below(what, value, limit, target, absolute=True):
    """A target of analyse() that `value`, a fraction, stays below `limit`; `target` says it in
    words. Missed, the note gives the margin (in percentage points with `absolute`)."""
    met = value < limit
    note = "" if met else f"missed by {pct(value - limit)}" + (" (absolute)" if absolute else "")
    return dict(what=what, value=pct(value), target=target, met=met, note=note)


def save_figure(fig, figdir, name):
    """Lays the figure out, writes it as FIGDIR/NAME.png (NAME_quick.png in the quick mode) at
    110 dpi and closes it; returns the file name."""
    fig.tight_layout()
    figname = name + ("_quick" if OPT.quick else "") + ".png"
    fig.savefig(f"{figdir}/{figname}", dpi=110)
    plt().close(fig)
    return figname
