"""Analytic start genomes: a module's first weights computed instead of evolved (spec key `start`).

    random      NEAT's small random weights (Table A.3): nothing here
    rest_pose   bias weights that put every target at its rest angle. The network maps a DoF's
                output s in [0, 1] to lo + s (hi - lo) and s = sigmoid(SLOPE * w) for a bias link
                of weight w (Eq. 2.1, bias input 1), so

                    w_j = logit((rest_j - lo_j) / (hi_j - lo_j)) / SLOPE

                with the fraction clipped to [REST_CLIP, 1 - REST_CLIP] for a rest angle at (or
                past) a range end. Evaluated through posing's own episode it scores 0.9996 of
                posing's maximum in one evaluation; the thesis evolves the same 27 weights.

The weights are a dict {(input key, output key): weight} over the module's initial links; links
that the start does not set (inputs other than the bias) start at 0 for CMA-ES's mean and with
NEAT's initial noise for NEAT.
"""

from __future__ import annotations

import math

from .contract import SIGMOID_SLOPE

REST_CLIP = 1e-3  # the fraction of a DoF's range kept from either end: |w| <= 1.40


def rest_pose_weight(lo: float, rest: float, hi: float) -> float:
    """The bias weight whose output is the rest angle: logit((rest - lo) / (hi - lo)) / SLOPE."""
    frac = min(1.0 - REST_CLIP, max(REST_CLIP, (rest - lo) / (hi - lo)))
    return math.log(frac / (1.0 - frac)) / SIGMOID_SLOPE


def start_weights(start: str, links: list, bias_key: int, lo, rest, hi) -> dict | None:
    """The module's start weights over `links` ((input key, output index) pairs), or None."""
    if start == "random":
        return None
    if start == "rest_pose":
        return {(i, o): rest_pose_weight(lo[o], rest[o], hi[o]) for i, o in links if i == bias_key}
    raise ValueError(f"unknown start {start!r}")
