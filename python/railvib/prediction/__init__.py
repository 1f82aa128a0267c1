"""The prediction: ground vibration at fixed receivers for one passby, in one-third octaves.

- :mod:`.spectra`: paper Eq. 24-35, the quasi-static and dynamic energy spectra at the
  receivers and their band levels (:func:`predict`, :class:`Prediction`).
- :mod:`.track_waves`: the track-ground waves at one frequency, the near-real poles of the
  track's transfer to the ground that the beta* rule resolves (and :class:`UndampedWaveWarning`
  where one crosses the real axis).
- :mod:`.undamped_crossings`: where such an undamped wave meets the moving-load lines (the
  rail receptance jumps in the excitation frequency there), and the rail-receptance table
  cut at those excitation frequencies.
- :mod:`.input_checks`: what valid inputs can still get wrong (a roughness spectrum that
  misses a band's wavelengths, a receiver on the track's footprint), and the warnings.
- :mod:`.passby`: the same model in time, passby time histories at the receivers, quasi-static
  and from roughness realisations (:func:`.passby.passby`, :class:`Passby`; ``TrainModel.passby``),
  their assessment metrics (:meth:`Passby.metrics`, :class:`PassbyMetrics`).
- :mod:`.assess`: passbys judged against a criterion, per receiver (:func:`assess`,
  :class:`PassbyAssessment`).
"""

from .input_checks import ReceiverOnTrackWarning, RoughnessCoverageWarning
from .track_waves import UndampedWaveWarning
from .assess import PassbyAssessment, assess
from .passby import Passby, PassbyMetrics
from .spectra import Prediction, predict

__all__ = ["Passby", "PassbyAssessment", "PassbyMetrics", "Prediction", "ReceiverOnTrackWarning", "RoughnessCoverageWarning", "UndampedWaveWarning",
           "assess", "predict"]
