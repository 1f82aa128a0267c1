"""railvib: ground-borne vibration from trains (Sheng, Jones & Thompson 2004).

Vehicles, an infinite track and a horizontally layered ground coupled in the
wavenumber-frequency domain. Conventions: :mod:`railvib.conventions`.
"""

from __future__ import annotations

from . import presets
from .layered_ground import HalfSpace, Layer, LayeredGround, SingularPointWarning, rayleigh_wave_speed
from .strip_load import ground_under_track, strip_load_response, track_ground_stiffness
from .winkler import WinklerFoundation

__version__ = "0.1.0"

__all__ = [
    "HalfSpace",
    "Layer",
    "LayeredGround",
    "SingularPointWarning",
    "WinklerFoundation",
    "ground_under_track",
    "presets",
    "rayleigh_wave_speed",
    "strip_load_response",
    "track_ground_stiffness",
]
