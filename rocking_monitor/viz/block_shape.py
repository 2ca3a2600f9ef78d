"""The block's outline on the deck for drawing (spec §0 and §1 conventions).

The base centre is at ``u`` [m] when the block stands flat. Rocking on the left corner
(``sigma = +1``, ``theta > 0``) the pivot is at ``x = u - b`` and the block turns
counter-clockwise by ``theta``; on the right corner (``sigma = -1``, ``theta < 0``) the
pivot is at ``u + b`` and it turns clockwise. Coordinates are deck coordinates, x along the
object's rocking axis, y up, in metres.
"""

from __future__ import annotations

import math

import numpy as np


def outline(theta: float, sigma: float, u: float, width: float, height: float) -> np.ndarray:
    """The closed outline (5, 2): pivot corner, the other bottom corner, the two top corners,
    the pivot again."""
    b = 0.5 * width
    s = 1.0 if sigma >= 0 else -1.0
    pivot = np.array([u - s * b, 0.0])
    body = np.array([[0.0, 0.0], [s * width, 0.0], [s * width, height], [0.0, height],
                     [0.0, 0.0]])
    c, sn = math.cos(theta), math.sin(theta)
    rot = np.array([[c, -sn], [sn, c]])
    return pivot + body @ rot.T


def centre_of_mass(theta: float, sigma: float, u: float, width: float,
                   height: float) -> np.ndarray:
    """Centre of mass (x, y) [m] of the drawn block (the mean of its corners)."""
    return outline(theta, sigma, u, width, height)[:4].mean(axis=0)
