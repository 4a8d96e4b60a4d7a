"""Buchner (2002) / Marrone et al. (2011) dam break, wall pressure at P1: not implemented yet."""
TITLE = "Wall pressure at P1 (Buchner 2002, Marrone et al. 2011)"
IMPLEMENTED = False
NOT_RUN = ("Not implemented yet: the case needs a pressure probe averaged over a small area of "
           "the wall (a documented averaging rule) and runs to t sqrt(g/H) = 7.3 at H/dx >= 40; "
           "it was left for lack of time (the reference is "
           "/work/shared/data/buchner2002_pressure_P1_trixiparticles.csv).")
