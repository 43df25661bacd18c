"""State views both footed simulators share (a mixin over their ``_state`` record)."""

from __future__ import annotations

from envs.ground.chipmunk import ANGLE


class FootedViews:
    """Clock, heel-off time, highest H on the ground and contact phase of a footed
    simulator (``_state`` with time, heel_off_time, max_ground_height; ``body_records``
    row 0 the foot; ``_model["flat_phi0"]``; ``on_ground``)."""

    @property
    def time(self) -> float:
        """Simulated time (s) since reset."""
        return float(self._state["time"][0])

    @property
    def heel_off_time(self) -> float | None:
        """End of the first physics step with the heel off the ground (s), or None."""
        t = self._state["heel_off_time"][0]
        return None if t < 0.0 else float(t)

    @property
    def max_ground_height(self) -> float:
        """Highest H (height_function) reached while on the ground since reset (m)."""
        return float(self._state["max_ground_height"][0])

    @property
    def phase(self) -> str:
        """ "flight", "flat" (the heel down) or "heel_off"."""
        if not self.on_ground:
            return "flight"
        return "flat" if self.body_records[0, ANGLE] >= self._model["flat_phi0"][0] else "heel_off"
