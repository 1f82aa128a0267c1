"""Input checks that name the parameter and the accepted range."""

from __future__ import annotations

import math

import numpy as np


def finite_number(name: str, value, *, minimum=None, maximum=None, minimum_inclusive=True,
                  maximum_inclusive=True) -> float:
    """Return ``value`` as a float, or raise ValueError naming ``name`` and the range."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(number):
        raise ValueError(f"{name} must be finite, got {value!r}")
    low_ok = minimum is None or (number >= minimum if minimum_inclusive else number > minimum)
    high_ok = maximum is None or (number <= maximum if maximum_inclusive else number < maximum)
    if not (low_ok and high_ok):
        lo = "" if minimum is None else ("[" if minimum_inclusive else "(") + f"{minimum:g}"
        hi = "" if maximum is None else f"{maximum:g}" + ("]" if maximum_inclusive else ")")
        if minimum is not None and maximum is not None:
            accepted = f"in {lo}, {hi}"
        elif minimum is not None:
            accepted = (">= " if minimum_inclusive else "> ") + f"{minimum:g}"
        else:
            accepted = ("<= " if maximum_inclusive else "< ") + f"{maximum:g}"
        raise ValueError(f"{name} must be {accepted}, got {number!r}")
    return number


def finite_array(name: str, values, *, minimum=None, minimum_inclusive=True) -> np.ndarray:
    """Return ``values`` as a float array, or raise ValueError naming ``name``."""
    array = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite everywhere")
    if minimum is not None:
        bad = array < minimum if minimum_inclusive else array <= minimum
        if np.any(bad):
            op = ">=" if minimum_inclusive else ">"
            raise ValueError(f"{name} must be {op} {minimum:g} everywhere, got {array[bad].flat[0]!r}")
    return array
