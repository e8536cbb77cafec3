"""pygame-ce drawing of the env: footprints with heading, sonar rays, goals and trails.

Headless-safe: ``rgb_array`` draws on an off-screen surface under SDL's dummy video driver, so it
runs without a display. Needs the ``render`` extra.
"""

from __future__ import annotations

import os
from collections import deque
from typing import Any

import numpy as np

from corca_env.physics.robot import footprint_segments
from corca_env.sensors.sonar import HEADINGS_DEG, MOUNTS_BODY_M
from corca_env.sim.frame import Frame

PIXELS_PER_M = 60
TRAIL_LENGTH = 150
BACKGROUND = (250, 250, 247)
WALL = (40, 40, 40)
SONAR = (255, 170, 80)
TRAIL = (190, 190, 210)


PALETTE = (
    (31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
    (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207),
)  # fmt: skip
"""Matplotlib's tab10 colours, cycled over the robots."""


class Renderer:
    """Draws :class:`~corca_env.sim.frame.Frame` snapshots (sonar rays only where they echo).

    Args:
        mode: ``rgb_array`` or ``human``.
        fps: Frame rate of the ``human`` window.
    """

    def __init__(self, mode: str, fps: int) -> None:
        if "DISPLAY" not in os.environ and "WAYLAND_DISPLAY" not in os.environ:
            os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless: draw off-screen
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        try:
            import pygame
        except ImportError as err:  # pragma: no cover - depends on the install
            raise ImportError(
                "rendering needs the render extra: pip install 'corca-env[render]'"
            ) from err
        self._pg = pygame
        self.mode = mode
        self.fps = fps
        self._window: Any = None
        self._clock = pygame.time.Clock()
        self._trails: list[deque[tuple[int, int]]] = []

    def reset(self) -> None:
        """Forget the trails of the previous episode."""
        self._trails = []

    def _to_px(
        self, xy: np.ndarray, bounds: tuple[float, float, float, float], height: int
    ) -> np.ndarray:
        return np.column_stack(
            ((xy[:, 0] - bounds[0]) * PIXELS_PER_M, height - (xy[:, 1] - bounds[1]) * PIXELS_PER_M)
        ).astype(int)

    def draw(self, frame: Frame) -> np.ndarray | None:
        """Draw one snapshot; return the RGB image in ``rgb_array`` mode."""
        pg = self._pg
        x0, y0, x1, y1 = frame.bounds
        bounds = (x0 - 0.5, y0 - 0.5, x1 + 0.5, y1 + 0.5)
        width = int((bounds[2] - bounds[0]) * PIXELS_PER_M)
        height = int((bounds[3] - bounds[1]) * PIXELS_PER_M)
        surface = pg.Surface((width, height))
        surface.fill(BACKGROUND)
        px = lambda xy: self._to_px(np.asarray(xy, float).reshape(-1, 2), bounds, height)  # noqa: E731
        for a, b in frame.walls:
            pg.draw.line(surface, WALL, *px([a, b]), 4)
        poses = frame.poses
        n = len(poses)
        if len(self._trails) != n:
            self._trails = [deque(maxlen=TRAIL_LENGTH) for _ in range(n)]
        centres = px(poses[:, :2])
        self._draw_sonar(surface, frame, px)
        boxes = footprint_segments(frame.corners_body, poses).reshape(n, 4, 4)[:, :, :2]
        for i in range(n):
            colour = PALETTE[i % len(PALETTE)]
            self._trails[i].append(tuple(centres[i]))
            if len(self._trails[i]) > 1:
                pg.draw.lines(surface, TRAIL, False, list(self._trails[i]), 2)
            goal = px(frame.goals[i])[0]
            pg.draw.circle(surface, colour, goal, 8, 2)
            pg.draw.line(surface, colour, goal - 6, goal + 6, 2)
            if not frame.active[i]:
                continue
            pg.draw.polygon(surface, colour, [tuple(p) for p in px(boxes[i])])
            nose = poses[i, :2] + 0.35 * np.array([np.cos(poses[i, 2]), np.sin(poses[i, 2])])
            pg.draw.line(surface, (255, 255, 255), centres[i], px(nose)[0], 3)
        if self.mode == "human":
            if self._window is None:
                pg.display.init()
                self._window = pg.display.set_mode((width, height))
            self._window.blit(surface, (0, 0))
            pg.event.pump()
            pg.display.flip()
            self._clock.tick(self.fps)
            return None
        return np.transpose(pg.surfarray.array3d(surface), (1, 0, 2)).copy()

    def _draw_sonar(self, surface: object, frame: Frame, px: object) -> None:
        pg = self._pg
        poses, ranges = frame.poses, frame.sonar_m
        angles = poses[:, 2:3] + np.radians(HEADINGS_DEG)[None, :]
        c, s = np.cos(poses[:, 2:3]), np.sin(poses[:, 2:3])
        mx, my = MOUNTS_BODY_M[None, :, 0], MOUNTS_BODY_M[None, :, 1]
        ox, oy = poses[:, 0:1] + c * mx - s * my, poses[:, 1:2] + s * mx + c * my
        ex, ey = ox + ranges * np.cos(angles), oy + ranges * np.sin(angles)
        starts = px(np.stack((ox, oy), -1))  # type: ignore[operator]
        ends = px(np.stack((ex, ey), -1))  # type: ignore[operator]
        echoes = ranges < frame.sonar_range_max_m
        for a, b in zip(starts[echoes.reshape(-1)], ends[echoes.reshape(-1)], strict=True):
            pg.draw.line(surface, SONAR, a, b, 1)

    def close(self) -> None:
        """Close the window."""
        if self._window is not None:
            self._pg.display.quit()
            self._window = None
