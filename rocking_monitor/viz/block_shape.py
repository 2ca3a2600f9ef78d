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


def _sign(x: float) -> float:
    return 0.0 if x == 0.0 or not math.isfinite(x) else math.copysign(1.0, x)


def box_pose(theta: float, theta_across: float, slide: tuple[float, float],
             size: tuple[float, float, float], yaw: float,
             position: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Where the object's box is in the deck frame (x forward, y to port, z up) [m]: its
    centre (3,) and its rotation as a quaternion (x, y, z, w), drawn with both tilts.

    ``theta`` [rad] tilts it in its along plane (> 0 leaning to its -x side, on its -x bottom
    edge), ``theta_across`` in its across plane (> 0 leaning to -y, on its -y edge); each
    turns about its pivot edge, which stands where the base's laid-flat position ``slide``
    (along, across) [m] puts it (spec §0: the pivot at ``u - sigma b``). ``size`` is
    (width, depth, height) [m]; the object's frame is turned by ``yaw`` [rad] and its base
    centre at rest is at ``position``. Both tilts at once (corner rocking) are drawn as the
    two turns composed, a picture, not the model."""
    b, d, h = 0.5 * size[0], 0.5 * size[1], 0.5 * size[2]
    s_x, s_y = _sign(theta), _sign(theta_across)
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(theta_across), math.sin(theta_across)
    turn_y = np.array([[ct, 0.0, -st], [0.0, 1.0, 0.0], [st, 0.0, ct]])  # leans x to -x
    turn_x = np.array([[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]])  # leans y to -y
    local = turn_y @ turn_x
    pivot = np.array([slide[0] - s_x * b, slide[1] - s_y * d, 0.0])
    centre = pivot + local @ np.array([s_x * b, s_y * d, h])
    cy, sy = math.cos(yaw), math.sin(yaw)
    deck = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return np.asarray(position, float) + deck @ centre, _quaternion(deck @ local)


def _quaternion(R: np.ndarray) -> np.ndarray:
    """The unit quaternion (x, y, z, w) of a rotation matrix (Shepperd's method)."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = ((R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s)
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        v = [0.0, 0.0, 0.0]
        v[i] = 0.25 * s
        v[j] = (R[j, i] + R[i, j]) / s
        v[k] = (R[k, i] + R[i, k]) / s
        q = (*v, (R[k, j] - R[j, k]) / s)
    return np.array(q)
