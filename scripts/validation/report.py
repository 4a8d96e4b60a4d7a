"""docs/validation.md from the result.json files of scripts/validate (nothing typed by hand)."""
import csv
import datetime
import glob
import importlib
import json
import os
import platform
import subprocess

from .common import OPT, ROOT, variants


def _git(*args):
    try:
        return subprocess.check_output(["git", "-C", ROOT] + list(args), text=True,
                                       stderr=subprocess.DEVNULL).strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _table(t):
    out = [f"*{t['title']}*", "", "| " + " | ".join(t["columns"]) + " |",
           "|" + "---|" * len(t["columns"])]
    for r in t["rows"]:
        out.append("| " + " | ".join(str(c) for c in r) + " |")
    if not t["rows"]:
        out.append("| " + " | ".join(["none (needs finished runs at more resolutions)"]
                                     + [""] * (len(t["columns"]) - 1)) + " |")
    return out + [""]


# The four MLS variants, in the order W-full, W-diffuse, WV-full, WV-diffuse (the comparison pairs
# them by position), and the work-precision benchmark's names of them (scripts/bench).
VARIANTS = [lab for lab, _, _ in variants()]
BENCH_NAMES = {lab: f"{d}-{w}" for lab, w, d in variants()}


def _number(cell):
    """A table cell's value ('9.62 %' -> 9.62), or None for a cell without one."""
    try:
        return float(cell.replace("%", "").strip())
    except ValueError:
        return None


def _variant_table(lines):
    """The MLS-variants table of a case section's lines: (columns, {variant: cells})."""
    for k, ln in enumerate(lines):
        if ln.startswith("*MLS variants") or ln.startswith("*Variants at"):
            cols = [c.strip() for c in lines[k + 2].strip().strip("|").split("|")]
            rows = {}
            for row in lines[k + 4:]:
                if not row.startswith("|"):
                    break
                cells = [c.strip() for c in row.strip().strip("|").split("|")]
                rows.setdefault(cells[0], cells)  # the first row of a variant: its coarsest
            return cols, rows
    return None, {}


def _bench_costs():
    """Cost of each variant relative to W-full, per a/dx, from the work-precision CSV."""
    path = os.path.join(ROOT, "docs", "performance", "work_precision.csv")
    if not os.path.exists(path):
        return path, {}, set()
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if r.get("exit_code", "0") == "0"]
    cost = {(r["variant"], r["a_over_dx"]): float(r["us_per_particle_step"]) for r in rows}
    ratios = {}
    for v, b in BENCH_NAMES.items():
        ratios[v] = {n: cost[(b, n)] / cost[("full-W", n)] for (bv, n) in cost
                     if bv == b and ("full-W", n) in cost}
    return path, ratios, {r["commit"] for r in rows}


def _variant_comparison(sections, cases):
    """The section that sets the four MLS variants side by side over the cases: each case's
    error measures (VARIANT_MEASURES of its module) read from its own variants table below, and
    the cost per particle-step from the work-precision benchmark."""
    L = ["## The MLS variants across the cases", "",
         "The W and W_V weightings and the full and diffuse derivatives, from each case's "
         "'MLS variants' table below (the first row of each variant, at the case's coarsest "
         "resolution; smaller is better in every column). The wall times in those tables are "
         "indicative only (the header says why), so the cost is taken from the work-precision "
         "benchmark, which measures it on a quiet machine.",
         "", "| case | measure | " + " | ".join(VARIANTS) + " | smallest |",
         "|---|---|" + "---|" * len(VARIANTS) + "---|"]
    wins = {"full": 0, "diffuse": 0, "tie": 0}
    wv_gap = []  # relative W / W_V differences at the same derivative
    for c in cases:
        m = importlib.import_module("validation." + c)
        cols, rows = _variant_table(sections.get(c, []))
        if not cols or not all(v in rows for v in VARIANTS):
            continue
        for what in getattr(m, "VARIANT_MEASURES", ()):
            if what not in cols:
                continue
            k = cols.index(what)
            cells = [rows[v][k] for v in VARIANTS]
            vals = [_number(x) for x in cells]
            if any(v is None for v in vals):
                continue
            best = min(vals)
            L.append(f"| {m.TITLE.split(' (')[0]} | {what} | " + " | ".join(cells) + " | "
                     + ", ".join(v for v, x in zip(VARIANTS, vals) if x == best) + " |")
            for full, diff in ((vals[0], vals[1]), (vals[2], vals[3])):
                wins["tie" if full == diff else "full" if full < diff else "diffuse"] += 1
            for w, wv in ((vals[0], vals[2]), (vals[1], vals[3])):
                if max(w, wv) > 0:
                    wv_gap.append((abs(w - wv) / max(w, wv), f"{m.TITLE.split(' (')[0]}, {what}"))
    L.append("")
    path, ratios, commits = _bench_costs()
    n = sum(wins.values())
    text = []
    if n:
        text.append(f"Full against diffuse derivative, same weighting, over {n} comparisons: "
                    f"the full derivative has the smaller error in {wins['full']}, the diffuse "
                    f"in {wins['diffuse']}, the same figure in {wins['tie']}.")
    if wv_gap:
        gaps = sorted(wv_gap)
        text.append(f"W against W_V, same derivative, over {len(gaps)} comparisons: the errors "
                    f"differ by a median {100 * gaps[len(gaps) // 2][0]:.1f} % of the larger, at "
                    f"most {100 * gaps[-1][0]:.1f} % ({gaps[-1][1]}); the weightings differ only "
                    "through V_j = m_j / rho_j.")
    if ratios.get("W-diffuse"):
        def span(v):
            r = sorted(ratios[v].values())
            return f"{r[0]:.3f} to {r[-1]:.3f}" if len(r) > 1 else f"{r[0]:.3f}"
        text.append("Cost per particle-step relative to W-full (the surge-front dam break at "
                    f"a/dx = {', '.join(sorted(ratios['W-diffuse'], key=float))}, 2 threads, "
                    f"`{os.path.relpath(path, ROOT)}` of `scripts/bench --suite work-precision`, "
                    f"commit{'s' if len(commits) > 1 else ''} {', '.join(sorted(commits))}): "
                    + "; ".join(f"{v} {span(v)}" for v in VARIANTS[1:] if ratios.get(v)) + ".")
    return L + [" ".join(text), ""] if text else L


PUSH_OUT_TARGET = 1e-4  # wall push-out corrections per fluid particle-step (issue 18)
ENERGY_TARGET = 0.01    # |energy residual| over the initial energy


def push_out_and_energy(summaries):
    """The section that reports, for every run of the report, how often the wall push-out held a
    wall (corrections per fluid particle-step, against PUSH_OUT_TARGET) and how well the energy
    budget closed (the residual over the initial energy, and the midpoint rule's measured share).
    `summaries` maps 'case/run' to that run's summary.json."""
    L = ["## Wall push-out and energy budget over the runs", "",
         "From each run's summary.json: the wall push-out's corrections per fluid particle-step "
         f"(the safety net should almost never fire: target at most {PUSH_OUT_TARGET:g}), and the "
         "energy budget's residual E(t) - E(0) - sum of the work of the non-conservative terms, "
         "over the initial total energy, with the share of it that is the midpoint rule's measured "
         f"time-integration error (docs/formulation.md, 'Energy budget'; target |residual| at "
         f"most {ENERGY_TARGET:.0%} of the initial energy). A run made before the budget existed "
         "has '-' there.", "",
         "| run | fluid particles | steps | push-out per fluid particle-step | at most "
         f"{PUSH_OUT_TARGET:g} | energy residual / initial energy | time-integration share |",
         "|---|---|---|---|---|---|---|"]
    over = []
    for run, s in sorted(summaries.items()):
        n = s["fluid_particles"] * s["steps"]
        rate = s["wall_corrections"] / n if n else 0.0
        ok = rate <= PUSH_OUT_TARGET
        if not ok:
            over.append(run)
        e0 = s.get("energy_start") or 0.0
        res = s.get("energy_residual")
        tie = s.get("energy_time_integration")
        rel = f"{res / e0:+.2e}" if res is not None and e0 else "-"
        share = f"{tie / res:.3f}" if res and tie is not None else "-"
        L.append(f"| {run} | {s['fluid_particles']} | {s['steps']} | {rate:.2e} | "
                 f"{'yes' if ok else 'no'} | {rel} | {share} |")
    L += ["", f"{len(over)} of {len(summaries)} runs exceed the push-out target"
          + (": the pressure does not hold the walls on its own in those flows (docs/formulation.md, "
             "Sec. 6)." if over else "."), ""]
    return L


def _summaries(cases):
    """summary.json of every run of the given cases in the output directory, by 'case/run'."""
    out = {}
    for c in cases:
        for q in glob.glob(os.path.join(OPT.out, c, "*", "*_summary.json")):
            with open(q) as f:
                out[f"{c}/{os.path.basename(os.path.dirname(q))}"] = json.load(f)
    return out


def _met(t):
    """The 'met' cell of a target: yes, or no with the target's note."""
    return "yes" if t["met"] else "no" + (": " + t["note"] if t["note"] else "")


def _previous(path, cases):
    """The summary rows and sections of the report already at path, by case, for the cases
    without a result.json in OUT: an OUT that holds only some cases (another worktree, a cleaned
    directory) updates those and keeps the others as they were, instead of 'not run'."""
    rows, sections = {}, {}
    if not os.path.exists(path):
        return rows, sections
    with open(path) as f:
        text = f.read()
    for ln in text.split("\n"):  # where the kept sections came from
        if ln.startswith("- commit `"):
            rows["_commit"] = ln.split("`")[1]
        if ln.startswith("- the runs were made at commit"):
            rows["_runs"] = ", ".join(x for i, x in enumerate(ln.split("(")[0].split("`"))
                                      if i % 2 == 1)
    titles = {importlib.import_module("validation." + c).TITLE: c for c in cases}
    for ln in text.split("\n"):
        for t, c in titles.items():
            if ln.startswith(f"| {t} |"):
                rows.setdefault(c, []).append(ln)
    parts = text.split("\n## ")
    for part in parts[1:]:
        head = part.split("\n", 1)[0].strip()
        if head in titles:
            sections[titles[head]] = ("## " + part).rstrip("\n").split("\n") + [""]
    return rows, sections


def write(path, figdir, cases):
    rel_fig = os.path.relpath(figdir, os.path.dirname(path))
    old_rows, old_sections = _previous(path, cases)
    results = {}
    for c in cases:
        p = os.path.join(OPT.out, c, "result.json")
        if os.path.exists(p):
            with open(p) as f:
                results[c] = json.load(f)
    quick = any(r.get("mode") == "quick" for r in results.values())
    commits = set()
    threads = {}  # run (case/label) -> OpenMP threads, from the run's summary
    for c in results:
        for p in glob.glob(os.path.join(OPT.out, c, "*", "command.json")):
            with open(p) as f:
                commits.add(json.load(f).get("commit", "not recorded"))
            for q in glob.glob(os.path.join(os.path.dirname(p), "*_summary.json")):
                with open(q) as f:
                    n = json.load(f).get("threads")
                if n is not None:
                    threads[f"{c}/{os.path.basename(os.path.dirname(p))}"] = int(n)
    usual = max(set(threads.values()), key=list(threads.values()).count) if threads else OPT.threads
    others = sorted(f"{n} in {r}" for r, n in threads.items() if n != usual)
    thread_text = (f"{usual} OpenMP thread{'s' if usual != 1 else ''} per run"
                   + (" (" + ", ".join(others) + ")" if others else ""))
    L = ["# Validation", "",
         "Generated by `scripts/validate" + (" --quick" if quick else "") + "` from the CSV and HDF5 "
         "output of its runs; every number, table and figure below comes from those files "
         "(do not edit by hand: rerun the script).", "",
         f"- commit `{_git('rev-parse', '--short', 'HEAD')}`"
         f"{' (with uncommitted changes)' if _git('status', '--porcelain', '--untracked-files=no', '--', '.', ':!docs/validation.md', ':!docs/validation') else ''}, "
         f"written {datetime.date.today().isoformat()} on {platform.machine()} with "
         f"{os.cpu_count()} cores;",
         ("- the runs were made at commit" + ("s " if len(commits) > 1 else " ")
          + ", ".join(f"`{c}`" for c in sorted(commits)) if commits else
          "- no run of this report is in its output directory") + " (the checkout's HEAD when each run "
         "started: a run made with `--binary` ran that binary, whatever it was built from; a "
         "finished run is reused while its case file and overrides are unchanged; `--force` "
         "reruns everything);",
         "- the machine was shared with other work while the runs ran (`nice -n 10`, "
         f"{thread_text}; `scripts/validate` runs one at a time, but runs made beside it by hand, which it reuses, may have shared the cores): wall times are indicative only;",
         "- run it all with `scripts/validate`, a subset with `scripts/validate CASE ...`, the coarse "
         "and short variant with `scripts/validate --quick` (the fast ctests); the full variants are "
         "also ctests with the label `validation`: `ctest --preset validation` "
         "(the default test preset excludes that label).", ""]
    kept = [importlib.import_module("validation." + c).TITLE for c in cases
            if c not in results and c in old_sections
            and importlib.import_module("validation." + c).IMPLEMENTED]
    if kept:
        L[-1:-1] = [f"- kept as they were in the previous report (commit `{old_rows.get('_commit', '?')}`"
                    f", runs at {old_rows.get('_runs', '?')}; no result of theirs in this output "
                    "directory): " + "; ".join(kept) + "."]
    L += ["## Summary", "", "| case | resolutions actually run | target | result | met |", "|---|---|---|---|---|"]
    for c in cases:
        m = importlib.import_module("validation." + c)
        r = results.get(c)
        if r is None and c in old_rows and m.IMPLEMENTED:
            L += old_rows[c]
            continue
        if r is None:
            L.append(f"| {m.TITLE} | {'not implemented yet' if not m.IMPLEMENTED else 'not run'} | | | |")
            continue
        if not r["targets"] and not r["checks"]:
            L.append(f"| {m.TITLE} | {r['ran']} | not evaluated: the resolution the target needs "
                     "was not run | | |")
        if not r["targets"]:  # quick mode: the limits that catch a broken solver
            for ch in r["checks"]:
                L.append(f"| {m.TITLE} | {r['ran']} | {ch['what']}: limit {ch['limit']} | "
                         f"{ch['value']:.4g} | {'yes' if ch['ok'] else 'no'} |")
        for t in r["targets"]:
            L.append(f"| {m.TITLE} | {r['ran']} | {t['what']}: {t['target']} | {t['value']} | "
                     f"{_met(t)} |")
    L.append("")
    sections = {c: _section(c, results.get(c), old_sections, rel_fig) for c in cases}
    L += _variant_comparison(sections, cases)
    L += push_out_and_energy(_summaries([c for c in cases if c in results]))
    for c in cases:
        L += sections[c]
    with open(path, "w") as f:
        f.write("\n".join(L))


def _section(c, r, old_sections, rel_fig):
    """The lines of case c's section: from its result, or as the previous report had it."""
    m = importlib.import_module("validation." + c)
    if r is None and c in old_sections and m.IMPLEMENTED:
        return old_sections[c]
    L = [f"## {m.TITLE}", ""]
    if r is None:
        return L + [m.NOT_RUN if hasattr(m, "NOT_RUN") else
                    ("Not implemented yet." if not m.IMPLEMENTED else "Not run in this report."),
                    ""]
    L += ["**Set-up.** " + r["setup"], "", f"**Ran:** {r['ran']} ({r['mode']} mode).", ""]
    if r.get("skipped"):
        L += ["**Not run** (over the CPU budget given to this report, `--budget`): "
              + "; ".join(r["skipped"]) + ".", ""]
    if r.get("stopped"):
        L += ["**Runs that stopped themselves** (exit code 3, the solver's diagnosis):", ""]
        L += [f"- {s}" for s in r["stopped"]] + [""]
    for f in r["figures"]:
        L += [f"![{c}]({rel_fig}/{f})", ""]
    for t in r["tables"]:
        L += _table(t)
    if r["targets"]:
        L += ["*Targets*", "", "| target | value | met |", "|---|---|---|"]
        for t in r["targets"]:
            L.append(f"| {t['what']}: {t['target']} | {t['value']} | {_met(t)} |")
        L.append("")
    for n in r["notes"]:
        L += [n, ""]
    return L
