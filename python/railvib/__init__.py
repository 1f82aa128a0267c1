"""railvib: ground-borne vibration from trains (Sheng, Jones & Thompson 2004).

Vehicles, an infinite track and a horizontally layered ground coupled in the
wavenumber-frequency domain. Conventions: :mod:`railvib.conventions`.
"""

from __future__ import annotations

from . import presets
from .layered_ground import HalfSpace, Layer, LayeredGround, SingularPointWarning, rayleigh_wave_speed
from .thin_layer import ThinLayerAccuracyWarning, ThinLayerModel, thin_layer_compliance

__version__ = "0.1.0"

__all__ = [
    "HalfSpace",
    "Layer",
    "LayeredGround",
    "SingularPointWarning",
    "ThinLayerAccuracyWarning",
    "ThinLayerModel",
    "presets",
    "rayleigh_wave_speed",
    "thin_layer_compliance",
]
