"""RGB frames of the worlds, drawn with NumPy alone (no pygame, no window).

Each function takes the world's state and returns a ``uint8`` array of shape
(height, width, 3), the frame ``render()`` gives with ``render_mode="rgb_array"``.
The pictures follow Gymnasium's layout (sizes, colours, which way is up) with
simple shapes; they are for videos and notebooks, not pixel-exact copies.
"""

from __future__ import annotations

from typing import Sequence, Tuple

import numpy as np

Color = Tuple[int, int, int]


def _canvas(height: int, width: int, color: Color = (255, 255, 255)) -> np.ndarray:
    frame = np.empty((height, width, 3), dtype=np.uint8)
    frame[:] = color
    return frame


def _bounds(frame: np.ndarray, lo_x: float, hi_x: float, lo_y: float, hi_y: float):
    h, w = frame.shape[:2]
    x0, x1 = max(int(np.floor(lo_x)), 0), min(int(np.ceil(hi_x)) + 1, w)
    y0, y1 = max(int(np.floor(lo_y)), 0), min(int(np.ceil(hi_y)) + 1, h)
    return x0, x1, y0, y1


def disk(frame: np.ndarray, cx: float, cy: float, r: float, color: Color) -> None:
    x0, x1, y0, y1 = _bounds(frame, cx - r, cx + r, cy - r, cy + r)
    if x0 >= x1 or y0 >= y1:
        return
    ys, xs = np.mgrid[y0:y1, x0:x1]
    mask = (xs + 0.5 - cx) ** 2 + (ys + 0.5 - cy) ** 2 <= r * r
    frame[y0:y1, x0:x1][mask] = color


def segment(frame: np.ndarray, a: Sequence[float], b: Sequence[float], width: float, color: Color) -> None:
    """A thick line from a to b with round ends (pixel coordinates, y down)."""
    half = width / 2.0
    x0, x1, y0, y1 = _bounds(
        frame, min(a[0], b[0]) - half, max(a[0], b[0]) + half, min(a[1], b[1]) - half, max(a[1], b[1]) + half
    )
    if x0 >= x1 or y0 >= y1:
        return
    ys, xs = np.mgrid[y0:y1, x0:x1]
    px, py = xs + 0.5 - a[0], ys + 0.5 - a[1]
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = np.clip((px * dx + py * dy) / length2, 0.0, 1.0) if length2 > 0 else np.zeros_like(px)
    mask = (px - t * dx) ** 2 + (py - t * dy) ** 2 <= half * half
    frame[y0:y1, x0:x1][mask] = color


def rect(frame: np.ndarray, x0: float, y0: float, x1: float, y1: float, color: Color) -> None:
    h, w = frame.shape[:2]
    xa, xb = int(round(max(x0, 0))), int(round(min(x1, w)))
    ya, yb = int(round(max(y0, 0))), int(round(min(y1, h)))
    if xa < xb and ya < yb:
        frame[ya:yb, xa:xb] = color


def pendulum_frame(theta: float, size: int = 500) -> np.ndarray:
    """The rod from the pivot; theta = 0 points up, positive is counter-clockwise."""
    frame = _canvas(size, size)
    scale = size / 4.4  # Gymnasium's bound of 2.2 on each side
    c = size / 2.0
    # Screen y grows downwards, so "up" is -y.
    tip = (c - np.sin(theta) * scale, c - np.cos(theta) * scale)
    segment(frame, (c, c), tip, 0.2 * scale, (204, 77, 77))
    disk(frame, c, c, 0.05 * scale, (0, 0, 0))
    return frame


def cartpole_frame(state: Sequence[float], x_threshold: float, length: float,
                   width: int = 600, height: int = 400) -> np.ndarray:
    """The cart on its track and the pole; positive theta leans right."""
    frame = _canvas(height, width)
    x, _, theta, _ = (float(v) for v in state)
    scale = width / (2 * x_threshold * 2)
    pole_len = scale * (2 * length)
    cart_w, cart_h, pole_w = 50.0, 30.0, 10.0
    track_y = height - 100.0
    cart_x = x * scale + width / 2.0
    rect(frame, 0, track_y, width, track_y + 1, (0, 0, 0))
    rect(frame, cart_x - cart_w / 2, track_y - cart_h, cart_x + cart_w / 2, track_y, (0, 0, 0))
    axle = (cart_x, track_y - cart_h * 0.75)
    tip = (axle[0] + np.sin(theta) * pole_len, axle[1] - np.cos(theta) * pole_len)
    segment(frame, axle, tip, pole_w, (202, 152, 101))
    disk(frame, axle[0], axle[1], pole_w / 2, (129, 132, 203))
    return frame


_LAKE_COLORS = {"S": (180, 210, 240), "F": (215, 235, 250), "H": (40, 60, 120), "G": (240, 200, 40)}


def frozen_lake_frame(lines: Sequence[str], state: int, cell: int = 64) -> np.ndarray:
    """The grid (start, ice, holes, goal) with the agent as a red disk."""
    rows, cols = len(lines), len(lines[0])
    frame = _canvas(rows * cell, cols * cell)
    for r, line in enumerate(lines):
        for c, ch in enumerate(line):
            rect(frame, c * cell + 1, r * cell + 1, (c + 1) * cell - 1, (r + 1) * cell - 1, _LAKE_COLORS[ch])
    r, c = divmod(int(state), cols)
    disk(frame, (c + 0.5) * cell, (r + 0.5) * cell, cell * 0.3, (200, 30, 30))
    return frame


def frozen_lake_text(lines: Sequence[str], state: int, last_action=None) -> str:
    """Gymnasium's "ansi" picture: the map with the agent's cell bracketed."""
    cols = len(lines[0])
    r, c = divmod(int(state), cols)
    out = []
    if last_action is not None:
        out.append(f"  ({['Left', 'Down', 'Right', 'Up'][int(last_action)]})")
    for i, line in enumerate(lines):
        out.append("".join(f"[{ch}]" if (i, j) == (r, c) else f" {ch} " for j, ch in enumerate(line)))
    return "\n".join(out) + "\n"
