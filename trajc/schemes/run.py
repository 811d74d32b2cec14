"""The input every scheme lowers: one run of consecutive segments with the same scheme."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trajc._frozen import readonly


@dataclass(frozen=True, slots=True)
class RunInput:
    """times (n,) s; positions (n, n_joints) rad or m; velocities and accelerations (n, n_joints)
    with NaN where the way-point leaves them to the scheme; blend_acceleration (n, n_joints),
    the magnitude of the parabolic-blend acceleration at each point (LSPB only, else NaN);
    limits: the joints' velocity, acceleration and jerk limits (n_joints,) each, inf where
    unknown (the schemes that need them: scurve; None where there are none, e.g. the timing
    law of a Cartesian segment); blend_jerk: (n_joints,) the jerk bound of LSPB blends
    (rad/s³, the jerk limit stretched with the run; inf where unknown, None: no bound)."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    blend_acceleration: np.ndarray
    limits: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    blend_jerk: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("times", "positions", "velocities", "accelerations", "blend_acceleration"):
            object.__setattr__(self, name, readonly(getattr(self, name)))
        if self.blend_jerk is not None:
            object.__setattr__(self, "blend_jerk", readonly(self.blend_jerk))
