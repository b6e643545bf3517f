"""Nominal configurations of the shipped robots (as in their files' headers), RWS box
half-widths, and random configurations around them, shared by benchmarks and tests."""

from __future__ import annotations

import numpy as np

NOMINAL = {
    "mopick": ([0.4, 0.4, 0.4], [[1.5, 1.5, 0.0], [-1.5, 1.5, 0.0], [-1.5, -1.5, 0.0], [1.5, -1.5, 0.0]]),
    "fastkit": ([1.7, 0.0, 1.2, 0.0, 0.0, 0.0], [[0.0, 0.0, 0.0], [3.4, 0.0, np.pi]]),
    "planar_2base_4cable": ([3.0, 1.5], [[0.0, 0.0, 0.0], [6.0, 0.0, np.pi]]),
    "planar_4base_8cable": ([3.0, 1.5, 0.0], [[0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [4.5, 0.0, np.pi],
                                              [6.0, 0.0, np.pi]]),
    "spatial_4base_8cable": ([2.0, 1.5, 1.2, 0.0, 0.0, 0.0],
                             [[0.0, 0.0, 0.6435011087932844], [4.0, 0.0, 2.498091544796509],
                              [4.0, 3.0, -2.498091544796509], [0.0, 3.0, -0.6435011087932844]]),
}
#: RWS box half-widths [fx, fy, fz, mx, my, mz]
HALF_WIDTHS = {"mopick": [2, 2, 2, 0, 0, 0], "fastkit": [5, 5, 5, 0.5, 0.5, 0.5],
               "planar_2base_4cable": [20, 0, 20, 0, 0, 0], "planar_4base_8cable": [10, 0, 10, 0, 2, 0],
               "spatial_4base_8cable": [10, 10, 10, 1, 1, 1]}


def sample_configurations(name: str, K: int, rng: np.random.Generator):
    """Random configurations around the nominal one: platform poses in a box between the
    bases (some outside the AWS), bases jittered (MoPICK's yaw anywhere)."""
    pl, bs = NOMINAL[name]
    B = np.repeat(np.array(bs, dtype=float)[None], K, axis=0)
    if name == "mopick":
        B[:, :, :2] += rng.uniform(-0.3, 0.3, (K, 4, 2))
        B[:, :, 2] = rng.uniform(-np.pi, np.pi, (K, 4))
        P = np.c_[rng.uniform(-1.2, 1.2, (K, 2)), rng.uniform(0.1, 1.3, K)]
    elif name == "fastkit":
        B[:, 1, 0] = rng.uniform(2.2, 4.0, K)
        B[:, :, 1] += rng.uniform(-0.1, 0.1, (K, 2))
        B[:, :, 2] += rng.uniform(-0.05, 0.05, (K, 2))
        P = np.c_[rng.uniform(0.6, B[:, 1, 0] - 0.6), rng.uniform(-0.25, 0.25, K),
                  rng.uniform(0.2, 2.3, K), rng.uniform(-0.3, 0.3, (K, 3))]
    elif name == "planar_2base_4cable":
        B[:, :, 0] += rng.uniform(-0.5, 0.5, (K, 2))
        P = np.c_[rng.uniform(0.8, 5.2, K), rng.uniform(0.2, 3.2, K)]
    elif name == "planar_4base_8cable":
        B[:, :, 0] += rng.uniform(-0.2, 0.2, (K, 4))
        P = np.c_[rng.uniform(2.0, 4.0, K), rng.uniform(0.6, 2.8, K), rng.uniform(-0.7, 0.7, K)]
    else:
        B[:, :, :2] += rng.uniform(-0.2, 0.2, (K, 4, 2))
        B[:, :, 2] += rng.uniform(-0.1, 0.1, (K, 4))
        P = np.c_[rng.uniform(0.6, 3.4, K), rng.uniform(0.4, 2.6, K), rng.uniform(0.3, 2.3, K),
                  rng.uniform(-0.35, 0.35, (K, 3))]
    return P, B
