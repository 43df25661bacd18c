"""pygame drawing of the ankle-only jumper (imported only when rendering is requested).

The foot (toe -> ankle, with a schematic heel), the body as a line from the ankle through its
COM, the calf muscle coloured by torque / 340 N m (blue 0 -> red 1), the ground reaction as
an arrow at the toe and the COM as a disc.
"""

from __future__ import annotations

import math

import numpy as np

from envs._pygame import PygameCanvas
from envs.constants import GRAVITY

WIDTH, HEIGHT = 360, 480
SCALE = 190.0  # px per m
_HEEL_BACK_M = 0.06  # schematic heel behind the ankle, on the floor when the foot is flat


def _rotate(v: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _heel_in_foot_frame(b) -> np.ndarray:
    """The heel in the foot's frame: on the floor, _HEEL_BACK_M behind the ankle, when flat."""
    t1 = math.radians(b.theta1_flat_deg)
    com = b.l1_m * np.array([-math.cos(t1), math.sin(t1)])
    heel = np.array([-b.foot_m * math.cos(t1) - _HEEL_BACK_M, 0.0])
    return _rotate(heel - com, -(math.pi - t1))


class AnkleRenderer(PygameCanvas):
    """Draws an :class:`envs.ankle.simulator.AnkleSimulator` state."""

    def __init__(self, human: bool = False, fps: int = 50) -> None:
        super().__init__(WIDTH, HEIGHT, human, fps)

    def _px(self, p) -> tuple[int, int]:
        return int(WIDTH * 0.55 + p[0] * SCALE), int(HEIGHT * 0.92 - p[1] * SCALE)

    def draw(self, sim) -> np.ndarray:
        pg, surf, b = self.pg, self.surface, sim.body_params
        surf.fill((250, 250, 250))
        ground_y = self._px((0, 0))[1]
        pg.draw.line(surf, (90, 90, 90), (0, ground_y), (WIDTH, ground_y), 2)
        rec = sim.body_records
        e1 = np.array([math.cos(rec[0, 0]), math.sin(rec[0, 0])])  # toe -> ankle
        e2 = np.array([math.cos(rec[1, 0]), math.sin(rec[1, 0])])  # ankle -> body COM
        toe = rec[0, 1:3] - b.l1_m * e1
        ankle = rec[0, 1:3] + b.l2_m * e1
        heel = rec[0, 1:3] + _rotate(_heel_in_foot_frame(b), rec[0, 0])
        head = ankle + 1.6 * b.l3_m * e2
        frac = float(np.clip(sim.torque / 340.0, 0.0, 1.0))
        colour = (int(40 + 215 * frac), 60, int(220 - 200 * frac))
        calf = ankle + 0.45 * e2 - 0.04 * np.array([-e2[1], e2[0]])
        pg.draw.line(surf, colour, self._px(calf), self._px(heel), 5)
        pg.draw.polygon(surf, (30, 30, 30), [self._px(toe), self._px(ankle), self._px(heel)], 3)
        pg.draw.line(surf, (30, 30, 30), self._px(ankle), self._px(head), 6)
        pg.draw.circle(surf, (30, 30, 30), self._px(ankle), 5)
        pg.draw.circle(surf, (20, 150, 60), self._px(sim.com), 7)
        if sim.on_ground:
            tip = toe + sim.grf / (sim.total_mass * GRAVITY) * 0.25  # 0.25 m per body weight
            pg.draw.line(surf, (230, 120, 20), self._px(toe), self._px(tip), 3)
        text = f"t {sim.time:5.3f} s  {sim.phase}  H {sim.height_function():.3f} m"
        surf.blit(self.font.render(text, True, (0, 0, 0)), (8, 8))
        return self.present()
