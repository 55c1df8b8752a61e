"""The live view: the rendered scene with a small HUD strip under it (pygame).

The HUD shows the assist mode and device, the predicted subgoal and its probability,
the automation's authority as a bar, the cycle count and time, and the task's metric.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

HUD_HEIGHT = 64
#: Left edge of the authority bar in the HUD [px].
AUTHORITY_BAR_X = 80


@dataclass
class HudStatus:
    """What the HUD shows.

    Attributes:
        mode: the assist mode (``manual``, ``bsc``, ``bsc_sa``).
        device: the device's name.
        subgoal: the predicted subgoal's label, or ``None``.
        probability: its probability, or ``None``.
        authority: the automation's share of the command in [0, 1], or ``None``.
        cycles: completed cycles.
        t: time since reset [s].
        metric: ``label: value`` of the task's headline figure.
    """

    mode: str = "manual"
    device: str = ""
    subgoal: str | None = None
    probability: float | None = None
    authority: float | None = None
    cycles: int = 0
    t: float = 0.0
    metric: str = ""


def status_from_info(info: dict[str, Any], *, mode: str, device: str,
                     metric: tuple[str, str, str], labels: Any = None) -> HudStatus:
    """A :class:`HudStatus` from a step's ``info`` and the profile's metric.

    Reads BSC's ``target``, ``p_star`` and ``authority``, or vision shared control's
    ``assisting`` (authority 1 while it assists).
    """
    metrics = info.get("metrics", {}) or {}
    target = info.get("target")
    subgoal = None
    if target is not None and not isinstance(target, (str, bool)) and int(target) >= 0:
        k = int(target)
        name = labels[k] if labels is not None and k < len(labels) else None
        subgoal = f"{k}" + (f" {name}" if name not in (None, "") else "")
    elif isinstance(target, str):
        subgoal = target
    authority = info.get("authority")
    if authority is None and "assisting" in info:
        authority = 1.0 if info["assisting"] else 0.0
    key, label, fmt = metric
    value = metrics.get(key)
    try:
        text = fmt.format(value) if value is not None else "-"
    except (ValueError, TypeError):
        text = str(value)
    p = info.get("p_star")
    return HudStatus(mode=mode, device=device, subgoal=subgoal,
                     probability=None if p is None else float(p),
                     authority=None if authority is None else float(authority),
                     cycles=int(metrics.get("completed_cycles", 0) or 0),
                     t=float(info.get("t", 0.0)), metric=f"{label}: {text}")


class LiveView:
    """A pygame window (or an off-screen surface, headless) of ``width x height + HUD``.

    With ``surface`` (e.g. one pane of a side-by-side video, a subsurface of the
    window) it draws there and leaves the display alone: no window, no flip.
    """

    def __init__(self, width: int, height: int, title: str = "bsc-gym teleop",
                 surface: Any = None) -> None:
        """Open the window (or take ``surface``); the device's name belongs in ``title``."""
        import pygame

        self.pygame = pygame
        self.size = (int(width), int(height) + HUD_HEIGHT)
        self.owns_display = surface is None
        if surface is None:
            self.screen = pygame.display.set_mode(self.size)
            pygame.display.set_caption(title)
        else:
            if tuple(surface.get_size()) != self.size:
                raise ValueError(f"surface: expected size {self.size}, got "
                                 f"{tuple(surface.get_size())}")
            self.screen = surface
        self.font = pygame.font.Font(None, 20)
        #: the authority bar's length [px]
        self.bar_width = max(40, min(200, self.size[0] - AUTHORITY_BAR_X - 50))

    def draw(self, frame: np.ndarray | None, status: HudStatus | None = None) -> None:
        """Draw ``frame`` (``(H, W, 3)`` uint8) and the HUD; flip the display."""
        status = status if status is not None else HudStatus()
        pg = self.pygame
        screen = self.screen
        w, h = self.size
        screen.fill((20, 20, 24))
        if frame is not None:
            surf = pg.surfarray.make_surface(np.ascontiguousarray(frame.swapaxes(0, 1)))
            if surf.get_size() != (w, h - HUD_HEIGHT):
                surf = pg.transform.scale(surf, (w, h - HUD_HEIGHT))
            screen.blit(surf, (0, 0))
        y0 = h - HUD_HEIGHT
        pg.draw.rect(screen, (36, 36, 44), (0, y0, w, HUD_HEIGHT))
        white, grey = (235, 235, 235), (160, 160, 170)
        goal = "-" if status.subgoal is None else status.subgoal
        prob = "" if status.probability is None else f"  p={status.probability:.2f}"
        self._text(f"{status.mode.upper()}   subgoal {goal}{prob}", 6, y0 + 4, white)
        # authority bar: the automation's share of the command
        bx, bw = AUTHORITY_BAR_X, self.bar_width
        self._text("authority", 6, y0 + 23, grey)
        pg.draw.rect(screen, (70, 70, 80), (bx, y0 + 22, bw, 14), 1)
        if status.authority is not None:
            fill = int(round(bw * min(1.0, max(0.0, status.authority))))
            pg.draw.rect(screen, (70, 170, 255), (bx, y0 + 22, fill, 14))
            self._text(f"{status.authority:.2f}", bx + bw + 6, y0 + 23, white)
        else:
            self._text("-", bx + bw + 6, y0 + 23, grey)
        self._text(f"cycle {status.cycles}   t {status.t:.1f} s   {status.metric}",
                   6, y0 + 44, grey)
        if self.owns_display:
            pg.display.flip()

    def _text(self, text: str, x: int, y: int, colour: tuple[int, int, int]) -> None:
        self.screen.blit(self.font.render(text, True, colour), (x, y))

    def save(self, path: Any) -> None:
        """Save what is shown as a PNG."""
        self.pygame.image.save(self.screen, str(path))
