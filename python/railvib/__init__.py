"""railvib: ground-borne vibration from trains (Sheng, Jones & Thompson 2004).

Vehicles, an infinite track and a horizontally layered ground coupled in the
wavenumber-frequency domain. Conventions: :mod:`railvib.conventions`.
"""

from __future__ import annotations

from . import presets
from .dispersion import DispersionCurves, dispersion_curves
from .layered_ground import HalfSpace, Layer, LayeredGround, SingularPointWarning, rayleigh_wave_speed

__version__ = "0.1.0"

__all__ = [
    "DispersionCurves",
    "HalfSpace",
    "Layer",
    "LayeredGround",
    "SingularPointWarning",
    "dispersion_curves",
    "presets",
    "rayleigh_wave_speed",
]
