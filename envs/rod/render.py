"""pygame drawing of the rod jump (imported only when rendering is requested)."""

from __future__ import annotations

import math

import numpy as np

from envs._pygame import PygameCanvas
from envs.rod.params import RodParameters
from envs.rod.sim import RodState

WIDTH, HEIGHT = 480, 480


class RodRenderer(PygameCanvas):
    """Draws the rod, the ground, a torque gauge and the COM height marker."""

    def __init__(self, params: RodParameters, human: bool = False, fps: int = 50) -> None:
        super().__init__(WIDTH, HEIGHT, human, fps)
        self.params = params
        # Metres to pixels: show the rod standing, plus room for its flight.
        self.scale = HEIGHT / (2.2 * params.length)

    def _px(self, x: float, y: float) -> tuple[int, int]:
        return int(WIDTH * 0.3 + x * self.scale), int(HEIGHT * 0.9 - y * self.scale)

    def draw(self, s: RodState, torque: float, on_ground: bool, height_fn: float) -> np.ndarray:
        pg, surf, p = self.pg, self.surface, self.params
        surf.fill((250, 250, 250))
        pg.draw.line(surf, (80, 80, 80), (0, self._px(0, 0)[1]), (WIDTH, self._px(0, 0)[1]), 2)
        half = p.length / 2
        dx, dy = half * math.cos(s.theta), half * math.sin(s.theta)
        a, b = self._px(s.x - dx, s.y - dy), self._px(s.x + dx, s.y + dy)
        pg.draw.line(surf, (30, 60, 160), a, b, 8)
        pg.draw.circle(surf, (200, 40, 40), self._px(s.x, s.y), 6)
        # Height marker: the apex the COM would reach if it flew now (H).
        yh = self._px(0, height_fn)[1]
        pg.draw.line(surf, (200, 40, 40), (WIDTH - 80, yh), (WIDTH - 10, yh), 2)
        # Torque gauge (fraction of max_torque), drawn at the ground end.
        frac = torque / p.max_torque if p.max_torque > 0 else 0.0
        pg.draw.rect(surf, (220, 220, 220), (10, 10, 120, 14))
        pg.draw.rect(surf, (230, 120, 20), (10, 10, int(120 * frac), 14))
        if on_ground and frac > 0:
            pg.draw.arc(
                surf, (230, 120, 20), (a[0] - 25, a[1] - 25, 50, 50), 0.0, max(0.2, 3.0 * frac), 3
            )
        label = self.font.render(f"torque {frac:4.2f}   H {height_fn:5.3f} m", True, (0, 0, 0))
        surf.blit(label, (140, 8))
        return self.present()
