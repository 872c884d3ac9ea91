"""The curves of the target-following evaluation (section IV-D, Fig. 9), by name.

A curve maps a parameter u in [0, 1] (array, shape (n,)) to planar world points (n, 2) [m]
and starts at the origin, where every episode starts the robot facing +x. Numpy only, so the
command line can list the names without loading torch or the physics.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Curve = Callable[[np.ndarray], np.ndarray]


def square_wave(u: np.ndarray) -> np.ndarray:
    """Two periods of a 4 m long, 1 m high square wave along +x (a 12 m polyline)."""
    corners = np.array([[0, 0], [2, 0], [2, 1], [4, 1], [4, 0], [6, 0], [6, 1], [8, 1],
                        [8, 0]], dtype=float)
    return _along_polyline(corners, u)


def cosine_wave(u: np.ndarray) -> np.ndarray:
    """y = 0.5 (cos(2 pi x / 4) - 1) m for x in [0, 8] m: two periods, 1 m peak to peak."""
    x = 8.0 * np.asarray(u)
    return np.stack([x, 0.5 * (np.cos(2 * np.pi * x / 4.0) - 1.0)], axis=-1)


def figure_eight(u: np.ndarray) -> np.ndarray:
    """A 1:2 Lissajous eight, 4 m x 2 m: (2 sin(2 pi u), sin(4 pi u)) m."""
    phi = 2 * np.pi * np.asarray(u)
    return np.stack([2.0 * np.sin(phi), np.sin(2 * phi)], axis=-1)


def four_leaved_clover(u: np.ndarray) -> np.ndarray:
    """The rose r = 2 sin(2 phi) m, phi in [0, 2 pi]: four 2 m petals around the origin."""
    phi = 2 * np.pi * np.asarray(u)
    r = 2.0 * np.sin(2 * phi)
    return np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1)


def _along_polyline(corners: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Points at fractions `u` of the arc length of a polyline."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(corners, axis=0), axis=1))])
    at = np.asarray(u) * s[-1]
    return np.stack([np.interp(at, s, corners[:, 0]), np.interp(at, s, corners[:, 1])], axis=-1)


CURVES: dict[str, Curve] = {
    "square_wave": square_wave, "cosine_wave": cosine_wave,
    "figure_eight": figure_eight, "four_leaved_clover": four_leaved_clover,
}
