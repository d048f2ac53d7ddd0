"""The thesis's reference tables, as printed: one home that derive/, runtime/, tests and docs read.

Angles in degrees and points in millimetres, as the thesis prints them (these are reference
data at the edge, converted to SI where they are used). Table numbers are the thesis's
(see /work/shared/THESIS-GUIDE.md, chapters 4-6). Plain tuples and dicts: no imports.
"""

__all__ = ["TABLE6", "TABLE7", "TABLE10_POSE_DEG", "TABLE11", "TABLE12_GAINS", "TABLE13_GAINS",
           "TABLE14_POSE_DEG", "TABLE15", "TABLE16", "THESIS_POSES_DEG"]

#: Table 6, forward kinematics: (psi11 deg, psi21 deg, x mm, y mm).
TABLE6 = [(85, 0, 145.33, 119.38), (148, 32, 43.33, 109.67), (145, 35, 43.57, 121.11),
          (120, 60, 48.30, 196.14), (105, 75, 56.73, 222.70), (90, 90, 79.04, 229.32),
          (211, 111, 51.35, 193.87)]
#: Table 7, inverse kinematics, with its x and y columns put back in place (fig. 39's captions):
#: (x mm, y mm, psi11, psi21, psi12, psi22 deg).
TABLE7 = [(50, 170, 127.99, 48.24, -95.92, 83.73), (43, 101, 150.31, 29.94, -132.87, 125.90),
          (74, 146, 121.72, 30.31, -100.94, 98.96), (22, 192, 132.91, 67.38, -89.58, 63.93)]
#: Table 10, the tuning set-point (psi11, psi21 deg).
TABLE10_POSE_DEG = (133.4, 41.7)
#: Table 11: (Kcr, Tcr s) per joint, as printed.
TABLE11 = {"11": (1.0, 0.04), "21": (2.15, 0.04)}
#: Tables 12 (Ziegler-Nichols) and 13 (fine-tuned): (kp, ki, kd), each (joint 11, joint 21),
#: motor side, per rad.
TABLE12_GAINS = ((0.6, 1.29), (30.0, 64.5), (0.003, 0.00645))
TABLE13_GAINS = ((1.7, 2.3), (0.1, 0.1), (0.1, 0.1))
#: Table 14, the start (calibration) pose (psi11, psi21 deg).
TABLE14_POSE_DEG = (150.0, 30.0)
#: Tables 15 (horizontal) and 16 (vertical), the real robot's steady-state errors:
#: (set-point deg) -> (err11 deg, err21 deg, % of move 11, % of move 21), as printed.
TABLE15 = {(90, 90): (-0.16, 0.54, 0.3, 0.9), (120, 60): (-0.45, 0.41, 1.5, 1.4),
           (145, 35): (-0.93, 1.06, 18.6, 21.3), (148, 32): (-1.32, 0.76, 66.1, 37.9)}
TABLE16 = {(90, 90): (0.49, 0.05, -0.8, 0.1), (145, 35): (-2.75, 2.41, 55.1, 48.2)}
#: The thesis's tabulated active poses (deg): Table 6 rows 1-6, Table 7, Tables 10, 14, 15, 16.
THESIS_POSES_DEG = [(85, 0), (148, 32), (145, 35), (120, 60), (105, 75), (90, 90), (127.99, 48.24), (150.31, 29.94),
                    (121.72, 30.31), (132.91, 67.38), (133.4, 41.7), (150, 30)]
