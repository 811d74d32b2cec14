"""The joint limits a task is compiled against: one `Limits` per task, per joint in SI.

Position, velocity and effort come from the URDF (velocity × `velocity_scale`, effort ×
`effort_scale`); acceleration and jerk from the task's `limits:`. `inf` means unchecked
(STYLE §4). Every later stage — the schemes that need a limit, the time-optimal solver,
validation and retiming — reads this object and nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trajc._frozen import readonly
from trajc.joint_values import Order, or_fill
from trajc.robot import Robot
from trajc.task import Task


@dataclass(frozen=True, slots=True)
class Limits:
    """Per actuated joint, chain order, SI; inf = unchecked. velocity already scaled."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    effort: np.ndarray

    def __post_init__(self) -> None:
        for name in ("lower", "upper", "velocity", "acceleration", "jerk", "effort"):
            object.__setattr__(self, name, readonly(getattr(self, name)))


def of_task(task: Task, robot: Robot) -> Limits:
    """The limits of `task` on `robot`: the URDF's, scaled, and the task's own."""
    return Limits(
        lower=robot.limit_array("lower"),
        upper=robot.limit_array("upper"),
        velocity=robot.limit_array("velocity") * task.velocity_scale,
        acceleration=or_fill(task.acceleration_limit, robot, Order.ACCELERATION, np.inf),
        jerk=or_fill(task.jerk_limit, robot, Order.JERK, np.inf),
        effort=robot.limit_array("effort") * task.effort_scale,
    )
