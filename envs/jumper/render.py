"""pygame drawing of the jumper (imported only when rendering is requested).

Stick figure, muscles coloured by activation (blue 0 -> red 1), the ground contact as a dot
with the ground reaction as an arrow from it (at the toe, or at the heel of a heel landing),
and the centre of mass as a disc.  The muscle lines are schematic: each runs
between two points offset from the segments it spans (front/back of the limb).
"""

from __future__ import annotations

import math

import numpy as np

from envs._pygame import PygameCanvas
from envs.constants import GRAVITY

WIDTH, HEIGHT = 400, 480
SCALE = 230.0  # px per m
# (segment, fraction from distal end, side) for origin and insertion; side +1 = back.
_MUSCLE_LINES = {
    "SOL": ((1, 0.6, 1), (0, 1.0, 1)),
    "GAS": ((2, 0.95, 1), (0, 1.0, 1.6)),
    "OPF": ((1, 0.45, 0.6), (0, 0.9, 0.6)),
    "TA": ((1, 0.7, -1), (0, 0.5, -1)),
    "VAS": ((2, 0.6, -1), (1, 0.9, -1)),
    "RF": ((3, 0.05, -1.6), (1, 0.9, -1.6)),
    "HAMS": ((3, 0.0, 1.6), (1, 0.85, 1.6)),
    "GMAX": ((3, 0.15, 1), (2, 0.7, 1)),
}
_OFFSET_M = 0.03


class JumperRenderer(PygameCanvas):
    """Draws a :class:`envs.jumper.simulator.JumperSimulator` state."""

    def __init__(self, human: bool = False, fps: int = 50) -> None:
        super().__init__(WIDTH, HEIGHT, human, fps)

    def _px(self, p) -> tuple[int, int]:
        return int(WIDTH * 0.6 + p[0] * SCALE), int(HEIGHT * 0.92 - p[1] * SCALE)

    def draw(self, sim) -> np.ndarray:
        from envs.jumper.muscle_params import MUSCLES

        pg, surf = self.pg, self.surface
        bp = sim.body_params
        surf.fill((250, 250, 250))
        ground_y = self._px((0, 0))[1]
        pg.draw.line(surf, (90, 90, 90), (0, ground_y), (WIDTH, ground_y), 2)
        distal = []
        dirs = []
        for i in range(4):
            e = np.array([math.cos(sim.phi[i]), math.sin(sim.phi[i])])
            distal.append(sim.pos[i] - bp.com_from_distal_m[i] * e)
            dirs.append(e)
        pts = [*distal, distal[3] + bp.length_m[3] * dirs[3]]

        def anchor(seg, frac, side):
            e = dirs[seg]
            n = np.array([-e[1], e[0]])
            return distal[seg] + frac * bp.length_m[seg] * e + side * _OFFSET_M * n

        act = sim.muscles.state[0]
        for k, name in enumerate(MUSCLES):
            a0, a1 = _MUSCLE_LINES[name]
            c = float(np.clip(act[k], 0.0, 1.0))
            colour = (int(40 + 215 * c), 60, int(220 - 200 * c))
            pg.draw.line(surf, colour, self._px(anchor(*a0)), self._px(anchor(*a1)), 4)
        for i in range(4):
            pg.draw.line(surf, (30, 30, 30), self._px(pts[i]), self._px(pts[i + 1]), 6)
        for p in pts[1:4]:
            pg.draw.circle(surf, (30, 30, 30), self._px(p), 5)
        pg.draw.circle(surf, (20, 150, 60), self._px(sim.com), 7)
        if sim.on_ground:  # the contact (the toe, or a landed heel) and the reaction there
            weight = sim.total_mass * GRAVITY
            contact = np.asarray(sim._state["pin_point"][0])
            tip = contact + sim.grf / weight * 0.25  # 0.25 m per body weight
            pg.draw.circle(surf, (230, 120, 20), self._px(contact), 5)
            pg.draw.line(surf, (230, 120, 20), self._px(contact), self._px(tip), 3)
        text = f"t {sim.time:5.3f} s  {sim.phase}  H {sim.height_function():.3f} m"
        surf.blit(self.font.render(text, True, (0, 0, 0)), (8, 8))
        return self.present()
