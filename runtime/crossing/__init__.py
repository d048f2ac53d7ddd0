"""Crossing the parallel singularity on purpose (issue 18): the planner (:mod:`.planner`), the
emulated rig without its stops (:mod:`.rig`), the planned crossing tracked on it
(:mod:`.track`), its record for docs/singularity.md, and the figure (:mod:`.figure`)."""
from .planner import (CrossingPath, CrossingPlanError, Plan, TimeLaw, UnboundedTorqueError, check_crossing,
                      crossing_path, plan_crossing, quintic, singular_configuration)
from .rig import FullRig, FullRigLog
from .track import TrackResult, track_crossing

__all__ = ["CrossingPath", "CrossingPlanError", "Plan", "TimeLaw", "UnboundedTorqueError", "check_crossing",
           "crossing_path", "plan_crossing", "quintic", "singular_configuration", "plan_crossing_record", "FullRig", "FullRigLog", "TrackResult", "track_crossing"]


def plan_crossing_record(robot) -> dict:
    from .record import planner_record
    return planner_record(robot)
