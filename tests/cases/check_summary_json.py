#!/usr/bin/python3
"""summary.json is valid JSON whatever the strings in it hold: a short run writes into an output
directory whose name has a quote, a backslash and a tab; the summary's checkpoint path then holds
them, and json.load must read it back exactly. Its "settings" are the case's values, from the key
declarations: a --set value, a default, an enum by its canonical spelling.

    check_summary_json.py --run MLSPH_RUN --case CASE.toml --out DIR
"""
import argparse
import json
import os
import shutil
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--run", required=True)
    ap.add_argument("--case", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.out, ignore_errors=True)
    out = os.path.join(a.out, 'say "hi" \\ back\tslash')
    cmd = [a.run, a.case, "-o", out, "-q", "--threads", "1",
           "--set", "particles.spacing=0.2", "--set", "time.end=0.02",
           "--set", "output.interval=0.01", "--set", "particles.mls_weighting=W_V"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"FAIL: {cmd} exited {r.returncode}\n{r.stdout}\n{r.stderr}")
    names = [n for n in os.listdir(out) if n.endswith("_summary.json")]
    if len(names) != 1:
        sys.exit(f"FAIL: expected one *_summary.json in {out!r}, found {names}")
    path = os.path.join(out, names[0])
    with open(path, encoding="utf-8") as f:
        try:
            s = json.load(f)
        except json.JSONDecodeError as e:
            sys.exit(f"FAIL: {path!r} is not valid JSON: {e}")
    want = os.path.join(out, names[0][:-len("_summary.json")] + ".checkpoint.h5")
    if s["checkpoint"] != want:
        sys.exit(f"FAIL: checkpoint {s['checkpoint']!r}, expected {want!r}")
    for k in ("case", "fluids", "error", "steps", "energy_work", "memory_bytes", "frames"):
        if k not in s:
            sys.exit(f"FAIL: no key {k!r} in {path!r}")
    st = s["settings"]
    got = (st["particles"]["spacing"], st["time"]["end"], st["particles"]["mls_weighting"],
           st["limits"]["max_memory_gib"], len(st["physics"]["gravity"]), len(st["fluid"]))
    want = (0.2, 0.02, "WV", 16, s["dimension"], len(s["fluids"]))
    if got != want:
        sys.exit(f"FAIL: settings {got}, expected {want}")
    print(f"ok: {path!r} parses; checkpoint {s['checkpoint']!r}; settings {got}")


if __name__ == "__main__":
    main()
