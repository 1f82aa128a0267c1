"""railvib: ground-borne vibration from trains (Sheng, Jones & Thompson 2004).

Vehicles, an infinite track and a horizontally layered ground coupled in the
wavenumber-frequency domain. Conventions: :mod:`railvib.conventions`.
"""

from __future__ import annotations

from . import assessment, presets, roughness
from .ground import (DispersionCurves, HalfSpace, Layer, LayeredGround, SingularPointWarning,
                     ThinLayerAccuracyWarning, ThinLayerModel, WinklerFoundation, dispersion_curves,
                     ground_under_track, rayleigh_wave_speed, strip_load_response, thin_layer_compliance,
                     track_ground_stiffness)
from .paper import reproduce_paper
from .prediction import (Passby, PassbyAssessment, PassbyMetrics, Prediction, ReceiverOnTrackWarning,
                         RoughnessCoverageWarning, UndampedWaveWarning, assess, predict, spectra)
from .roughness import RoughnessSpectrum
# The subpackage, callable: rv.study(...) runs a study (railvib.study.run_study). Dask and
# xarray are imported only when one runs.
from . import study
from .third_octave_bands import ThirdOctaveBands
from .track import (BallastedTrack, Beam, ConvergenceWarning, CriticalSpeed, DynamicAmplification, Mass,
                    MovingLoadResult, ResponseLine, SlabTrack, Spring, TrackDispersionCurves, TrackGround, TrackStack,
                    WavenumberGrid, critical_speed, dynamic_amplification)
from .vehicle import (BogieVehicle, FreightBogieVehicle, HertzContact, HystereticSpring, MatrixVehicle,
                      ParallelSpringDamper, SingleAxleVehicle, SpringWithSeriesDamper, Train, TrainModel,
                      TwoAxleWagon, Vehicle, WheelRailResponse)

from .version import __version__

__all__ = [
    "__version__",
    "BallastedTrack",
    "Beam",
    "BogieVehicle",
    "ConvergenceWarning",
    "CriticalSpeed",
    "DispersionCurves",
    "DynamicAmplification",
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
    "Passby",
    "PassbyAssessment",
    "PassbyMetrics",
    "Prediction",
    "ReceiverOnTrackWarning",
    "ResponseLine",
    "RoughnessCoverageWarning",
    "RoughnessSpectrum",
    "SingleAxleVehicle",
    "SingularPointWarning",
    "SlabTrack",
    "Spring",
    "SpringWithSeriesDamper",
    "ThinLayerAccuracyWarning",
    "ThinLayerModel",
    "ThirdOctaveBands",
    "TrackDispersionCurves",
    "TrackGround",
    "TrackStack",
    "Train",
    "TrainModel",
    "TwoAxleWagon",
    "UndampedWaveWarning",
    "Vehicle",
    "WavenumberGrid",
    "WheelRailResponse",
    "WinklerFoundation",
    "assess",
    "assessment",
    "critical_speed",
    "dispersion_curves",
    "dynamic_amplification",
    "ground_under_track",
    "predict",
    "presets",
    "rayleigh_wave_speed",
    "reproduce_paper",
    "study",
    "roughness",
    "spectra",
    "strip_load_response",
    "thin_layer_compliance",
    "track_ground_stiffness",
]
