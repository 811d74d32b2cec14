"""The modes of a segment that the task language names: its space, the orientation
interpolation of a Cartesian segment, and what a pose constrains for IK. StrEnums, so that
they read and print as the words of the task file."""

from __future__ import annotations

from enum import StrEnum


class Space(StrEnum):
    """Where a segment is interpolated (`space:`)."""

    JOINT = "joint"
    CARTESIAN = "cartesian"  # the TCP on a line (or held), joints by IK along it
    AUTO = "auto"  # chosen per segment by TCP travel and rotation (resolved before IK)


class Orientation(StrEnum):
    """Orientation interpolation of a Cartesian segment (`orientation:`)."""

    SLERP = "slerp"  # about one fixed axis, the shortest way
    EULER = "euler"  # roll-pitch-yaw angles about the start orientation (notes' composition)


class Constraint(StrEnum):
    """What a TCP pose prescribes to IK."""

    FULL = "full"  # position and orientation
    AXIS = "axis"  # position and the direction of the tool z axis (`tool_axis:`)
    POSITION = "position"  # position only (`orientation: free`)
