"""Reader of what mlsph-run writes into an output directory (docs/output.md):

    import mlsph
    run = mlsph.load("out/dambreak2fluid")      # or load(dir, name="dambreak2fluid")
    f = run.frames[-1]                           # f.time, f.step, f.points, f.fields["pressure"]
    run.series["total_energy"]                   # NAME_globals.csv, one numpy array per column
    run.summary["exit_code"], run.case_text      # NAME_summary.json; the case file's text
"""
from .output import Frame, Fields, Run, load, run_names

__all__ = ["Frame", "Fields", "Run", "load", "run_names"]
