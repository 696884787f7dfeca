"""Person tracking (thesis §5.1): the default ``tourguide.tracking`` plug-in.

``tracker`` holds the leg extraction and the particle filters, ``clearmot`` the CLEAR-MOT
scorer, ``logs`` the offline readers for recorded scans (ROS 1 bags, CARMEN logs) and
``bench`` the benchmark functions registered with ``tourguide bench``.
"""

from .tracker import (
    METHODS,
    LegObservations,
    PeopleTracker,
    TrackingParams,
    TrackingPlugin,
    extract_legs,
    make_plugin,
    merge_legs,
    scan_points,
)

__all__ = [
    "METHODS",
    "LegObservations",
    "PeopleTracker",
    "TrackingParams",
    "TrackingPlugin",
    "extract_legs",
    "make_plugin",
    "merge_legs",
    "scan_points",
]
