"""BVH in and out: reader (parse any hierarchy), writer (the app's skeleton), retarget (any rig → the layout)."""

from s2m.data.bvh.reader import BVH, BVHError, Joint, read_bvh
from s2m.data.bvh.retarget import NAME_MAPS, REQUIRED, JointLimitWarning, limit_report, resolve_map, to_layout
from s2m.data.bvh.writer import write_bvh

__all__ = [
    "BVH",
    "BVHError",
    "Joint",
    "NAME_MAPS",
    "REQUIRED",
    "JointLimitWarning",
    "limit_report",
    "read_bvh",
    "resolve_map",
    "to_layout",
    "write_bvh",
]
