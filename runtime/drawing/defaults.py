"""Documented defaults of the drawing pipeline, in one light module (the CLI reads them
without importing SciPy or ezdxf)."""

#: Smallest allowed |sin| of the three singularity angles (see fit.py): 14.5 deg from alignment.
DEFAULT_CONDITIONING = 0.25
#: Chord tolerance at the final size (m): 0.05 mm.
DEFAULT_TOLERANCE = 5e-5
#: Tool speed (m/s) and tangential acceleration (m/s^2).
DEFAULT_SPEED = 0.025
DEFAULT_ACCEL = 0.25
#: Controllers of the HIL client (the first is the default).
CONTROLLERS = ("pid+ff", "pid", "computed-torque")
#: Pen width (m): the spacing of fill strokes and the size of a POINT's dot: 0.5 mm.
DEFAULT_PEN_WIDTH = 5e-4

#: The columns of a drawing's trace.csv (m, s; pen 1 down).
TRACE_COLUMNS = ("t", "x_target", "y_target", "x", "y", "pen")
