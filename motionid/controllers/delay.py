"""Delayed states between samples: smooth (C^1) cubic-convolution interpolation.

A controller with feedback delays asks for the state at ``t - d``. The optimizer and the
simulator both hold the state only at samples ``t - j h`` (``j = 0, 1, ... L``); a
:class:`DelayLine` gives the state at any lag ``d`` in ``[0, L h]`` as

    x(t - d) = sum_j K(d / h - j) x(t - j h)

with Keys' cubic-convolution kernel ``K`` (``a = -1/2``; Keys 1981, IEEE Trans ASSP 29:1153).
``K`` interpolates (``x(t - j h)`` is returned exactly at ``d = j h``), reproduces quadratics,
and is continuously differentiable in ``d``, so an identified delay has a gradient everywhere.
The lag ``-1`` that the kernel needs for ``d < h`` is replaced by lag 0 (the present sample),
and lags beyond ``L`` by lag ``L``. The optimizer takes the first ``L`` intervals of a window
as the history of the rest (their states are tracked, their dynamics not imposed).

With a numeric delay (a Python or NumPy float) the four weights are computed here and the
result is an exact linear combination of four samples; with a CasADi delay the weights are
piecewise-cubic expressions over all ``L + 1`` samples.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np

from motionid.errors import MotionIdError


def keys_kernel(s: Any) -> Any:
    """Keys' cubic-convolution kernel (``a = -1/2``) of a number or a CasADi expression."""
    if isinstance(s, ca.SX | ca.MX | ca.DM):
        a = ca.fabs(s)
        inner = (1.5 * a - 2.5) * a * a + 1.0
        outer = ((-0.5 * a + 2.5) * a - 4.0) * a + 2.0
        return ca.if_else(a < 1, inner, ca.if_else(a < 2, outer, 0.0))
    a = abs(float(s))
    if a < 1:
        return (1.5 * a - 2.5) * a * a + 1.0
    if a < 2:
        return ((-0.5 * a + 2.5) * a - 4.0) * a + 2.0
    return 0.0


def lags_needed(max_delay: float, step: float) -> int:
    """Highest sample lag ``L`` a delay line of spacing ``step`` [s] needs for ``max_delay`` [s]."""
    if max_delay <= 0:
        return 0
    return int(math.ceil(max_delay / step - 1e-9)) + 2


def is_numeric(value: Any) -> bool:
    """True for plain numbers and constant CasADi expressions."""
    if isinstance(value, ca.SX | ca.MX):
        return bool(value.is_constant())
    return True


class DelayLine:
    """The state at any lag from samples at lags ``0, h, 2h, ... L h``.

    Parameters
    ----------
    samples : sequence
        ``samples[j]`` is the state ``x(t - j h)`` (a CasADi or NumPy vector); ``samples[0]`` is
        the present state.
    step : float
        Spacing ``h`` of the samples [s].
    """

    def __init__(self, samples: Sequence[Any], step: float) -> None:
        if len(samples) < 1:
            raise MotionIdError("a delay line needs at least the present sample")
        if not step > 0:
            raise MotionIdError(f"delay line spacing must be positive, got {step!r} s")
        self.samples = list(samples)
        self.step = float(step)

    @property
    def max_lag(self) -> float:
        """Longest lag covered without clamping [s]."""
        return (len(self.samples) - 1) * self.step

    def __call__(self, delay: Any) -> Any:
        """State at ``t - delay`` (``delay`` in seconds, number or CasADi expression)."""
        L = len(self.samples) - 1
        if is_numeric(delay):
            d = float(ca.DM(delay)) if isinstance(delay, ca.SX | ca.MX) else float(delay)
            s = d / self.step
            base = math.floor(s)
            total = 0
            for j in range(base - 1, base + 3):
                wgt = keys_kernel(s - j)
                if wgt != 0.0:
                    total = total + wgt * self.samples[min(max(j, 0), L)]
            return total
        s = delay / self.step
        weights = [keys_kernel(s - j) for j in range(-1, L + 3)]
        total = 0
        for j, wgt in zip(range(-1, L + 3), weights, strict=True):
            total = total + wgt * self.samples[min(max(j, 0), L)]
        return total


def numeric_weights(delay: float, step: float, n_lags: int) -> np.ndarray:
    """Weights ``w_j`` (length ``n_lags + 1``) with ``x(t - delay) = sum_j w_j x(t - j step)``."""
    w = np.zeros(n_lags + 1)
    s = float(delay) / step
    base = math.floor(s)
    for j in range(base - 1, base + 3):
        w[min(max(j, 0), n_lags)] += keys_kernel(s - j)
    return w
