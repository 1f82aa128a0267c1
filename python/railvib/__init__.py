"""railvib: ground-borne vibration from trains (Sheng, Jones & Thompson 2004).

Vehicles, an infinite track and a horizontally layered ground coupled in the
wavenumber-frequency domain. Conventions: :mod:`railvib.conventions`.
"""

from __future__ import annotations

from . import presets, roughness, spectra
from .coupling import TrainModel, WheelRailResponse
from .dispersion import DispersionCurves, dispersion_curves
from .hertz_contact import HertzContact
from .layered_ground import HalfSpace, Layer, LayeredGround, SingularPointWarning, rayleigh_wave_speed
from .paper import reproduce_paper
from .roughness import RoughnessSpectrum
from .spectra import Prediction, predict
from .strip_load import ground_under_track, strip_load_response, track_ground_stiffness
from .suspensions import HystereticSpring, ParallelSpringDamper, SpringWithSeriesDamper
from .thin_layer import ThinLayerAccuracyWarning, ThinLayerModel, thin_layer_compliance
from .third_octave_bands import ThirdOctaveBands
from .track_ground import ConvergenceWarning, MovingLoadResult, ResponseLine, TrackGround, WavenumberGrid
from .track_models import BallastedTrack, Beam, Mass, SlabTrack, Spring, TrackStack
from .train import Train
from .vehicle_models import BogieVehicle, FreightBogieVehicle, MatrixVehicle, SingleAxleVehicle, TwoAxleWagon
from .winkler import WinklerFoundation

__version__ = "0.1.0"

__all__ = [
    "BallastedTrack",
    "Beam",
    "BogieVehicle",
    "ConvergenceWarning",
    "DispersionCurves",
    "FreightBogieVehicle",
    "HalfSpace",
    "HertzContact",
    "HystereticSpring",
    "Layer",
    "LayeredGround",
    "Mass",
    "MatrixVehicle",
    "MovingLoadResult",
    "ParallelSpringDamper",
    "Prediction",
    "ResponseLine",
    "RoughnessSpectrum",
    "SingleAxleVehicle",
    "SingularPointWarning",
    "SlabTrack",
    "Spring",
    "SpringWithSeriesDamper",
    "ThinLayerAccuracyWarning",
    "ThinLayerModel",
    "ThirdOctaveBands",
    "TrackGround",
    "TrackStack",
    "Train",
    "TrainModel",
    "TwoAxleWagon",
    "WavenumberGrid",
    "WheelRailResponse",
    "WinklerFoundation",
    "dispersion_curves",
    "ground_under_track",
    "predict",
    "presets",
    "rayleigh_wave_speed",
    "reproduce_paper",
    "roughness",
    "spectra",
    "strip_load_response",
    "thin_layer_compliance",
    "track_ground_stiffness",
]
