"""Rayleigh-Taylor instability (Hu & Adams setup): not implemented yet."""
TITLE = "Rayleigh-Taylor instability (density ratio 1.8, Re = 420)"
IMPLEMENTED = False
NOT_RUN = ("Not implemented yet: left for lack of time. It needs a closed, viscous two-fluid box "
           "[0,1] x [0,2] with no-slip walls and an initial interface y = 1 - 0.15 sin(2 pi x) "
           "(the `inside` expression of a fluid region can cut it), run to t = 15.")
