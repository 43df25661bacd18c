"""What a :class:`envs.jumper.simulator.JumperSimulator` state reads as: clock, segments,
joints, contact phase, the height function and the checks made on it (a mixin)."""

from __future__ import annotations

import numpy as np

from envs.constants import GRAVITY
from envs.ground.chipmunk import ANGLE, OMEGA
from envs.ground.views import FootedViews
from envs.jumper import kernel
from envs.jumper.body import joint_angles, joint_velocities


class StateViews(FootedViews):
    """Read-only views of the simulator's state record (``_state``, ``body_records``)."""

    @property
    def landing_grf_peak(self) -> float:
        """Highest vertical ground reaction (N) over the physics steps since the first
        touch-down, the impacts' impulses apart (they are in ``impacts``); 0 before it."""
        return float(self._state["landing_grf_peak"][0])

    @property
    def phi(self) -> np.ndarray:
        """Segment directions (4,) in rad (a view: copy to keep)."""
        return self.body_records[:, ANGLE]

    @property
    def phi_dot(self) -> np.ndarray:
        """Segment angular velocities (4,) in rad/s (a view)."""
        return self.body_records[:, OMEGA]

    @property
    def pos(self) -> np.ndarray:
        """Segment COM positions (4, 2) in m (a view)."""
        return self.body_records[:, 1:3]

    @property
    def vel(self) -> np.ndarray:
        """Segment COM velocities (4, 2) in m/s (a view)."""
        return self.body_records[:, 3:5]

    @property
    def joint_angles(self) -> np.ndarray:
        return joint_angles(self.phi)

    @property
    def joint_velocities(self) -> np.ndarray:
        return joint_velocities(self.phi_dot)

    def height_function(self) -> float:
        """H = y_com + max(v_y, 0)^2 / 2g (m): the apex the COM reaches if it flies now."""
        if self.flight_height is not None:
            return self.flight_height
        vy = self.com_velocity[1]
        return float(self.com[1] + max(vy, 0.0) ** 2 / (2 * GRAVITY))

    def max_joint_gap(self) -> float:
        """Largest separation (m) of the two anchors of a joint (and of the toe pin on the
        ground): the check every physics step makes against MAX_JOINT_GAP_M."""
        return float(kernel.max_joint_gap(self._state, self._model, self.on_ground))

    def collapsed(self) -> bool:
        """The hip has sunk below COLLAPSE_HIP_HEIGHT_M or the trunk tipped past horizontal."""
        return bool(kernel.collapsed(self._state, self._model))

    def at_apex(self) -> bool:
        return (not self.on_ground) and self.com_velocity[1] <= 0.0
