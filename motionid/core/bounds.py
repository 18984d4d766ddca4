"""A law's parameter bounds with a user's overrides, checked."""

from __future__ import annotations

from typing import Any

import numpy as np

from motionid.errors import MotionIdError


def resolve_bounds(controller: Any, bounds: dict | None) -> tuple[np.ndarray, np.ndarray]:
    """The law's default bounds (SI units), overridden by ``{name: (lower, upper)}``.

    Raises
    ------
    MotionIdError
        For a name the law does not have, a pair that is not two numbers, or bounds that are
        not finite with lower <= upper (naming the parameter and the values).
    """
    lower, upper = (b.astype(float).copy() for b in controller.default_bounds())
    for name, pair in (bounds or {}).items():
        if name not in controller.parameter_names:
            raise MotionIdError(
                f"bounds: {controller.name} has no parameter {name!r}; it has "
                f"{', '.join(controller.parameter_names)}"
            )
        try:
            lo, hi = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise MotionIdError(f"bounds for {name!r} must be (lower, upper), got {pair!r}") from None
        i = controller.parameter_names.index(name)
        lower[i], upper[i] = lo, hi
    for i, name in enumerate(controller.parameter_names):
        if not (np.isfinite(lower[i]) and np.isfinite(upper[i]) and lower[i] <= upper[i]):
            raise MotionIdError(
                f"bounds for {name!r}: lower {lower[i]} must be finite and <= upper {upper[i]}"
            )
    return lower, upper
