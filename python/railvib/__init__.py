"""railvib: ground-borne vibration from trains (Sheng, Jones & Thompson 2004).

Vehicles, an infinite track and a horizontally layered ground coupled in the
wavenumber-frequency domain. Conventions: :mod:`railvib.conventions`.
"""

from __future__ import annotations

from . import presets
from .layered_ground import HalfSpace, Layer, LayeredGround, SingularPointWarning, rayleigh_wave_speed
from .track_ground import ConvergenceWarning, MovingLoadResult, ResponseLine, TrackGround, WavenumberGrid
from .track_models import BallastedTrack, Beam, Mass, SlabTrack, Spring, TrackStack
from .winkler import WinklerFoundation

__version__ = "0.1.0"

__all__ = [
    "BallastedTrack",
    "Beam",
    "ConvergenceWarning",
    "HalfSpace",
    "Layer",
    "LayeredGround",
    "Mass",
    "MovingLoadResult",
    "ResponseLine",
    "SingularPointWarning",
    "SlabTrack",
    "Spring",
    "TrackGround",
    "TrackStack",
    "WavenumberGrid",
    "WinklerFoundation",
    "presets",
    "rayleigh_wave_speed",
]
