"""The vehicle base class: what the train and the coupling need of any vehicle.

A vehicle is a linear system in vertical motion on N wheelsets. The coupling (paper Eq. 22)
needs of it only the receptance at the wheelsets Sigma_W(Omega) (Eq. 9), the contact
stiffness of each wheelset, the static axle loads, the axle positions along the vehicle and
its length. :class:`Vehicle` derives Sigma_W from three matrices that a subclass provides:

- ``_mass()``: M_V (n, n) [kg, kg m^2];
- ``_force()``: B (n, N), the generalised forces being -B P (paper Eq. 1);
- ``_stiffness(omega)``: K_V at angular frequencies omega [rad/s], (m,) -> (m, n, n), complex
  (suspension damping), without the contact springs;

and the attributes ``contact`` (a :class:`railvib.HertzContact` or a stiffness per wheelset
[N/m]), ``length`` [m], ``static_axle_loads`` [N] (N,), ``axle_offsets`` [m] (N,, behind the
front end, leading first), ``total_mass`` [kg] and ``degrees_of_freedom`` (names of the n
coordinates). A new vehicle type subclasses :class:`Vehicle` (as a frozen dataclass, like
the models in :mod:`railvib.vehicle.vehicle_models`) and registers a scenario-file name with
:func:`railvib.vehicle.vehicle_models.vehicle_type`.
"""

from __future__ import annotations

from typing import Union

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from ..conventions import angular_frequency
from .hertz_contact import HertzContact

#: A wheelset's contact: Hertz theory, or a stiffness per wheelset [N/m] (inf: rigid).
Contact = Union[HertzContact, float]


def checked_frequencies(frequency) -> np.ndarray:
    """frequency [Hz] as an array, finite and non-zero (a free vehicle's receptance is infinite at 0 Hz)."""
    f = np.asarray(frequency, dtype=float)
    if not np.all(np.isfinite(f)):
        raise ValueError("frequency must be finite [Hz]")
    if np.any(f == 0.0):
        raise ValueError("frequency must be non-zero [Hz]: a vehicle floats freely on its wheelsets "
                         "(K_V has rigid-body modes), so its receptance is infinite at 0 Hz")
    return f



#: Above this order the batched systems go to LAPACK (numpy), below to the engine's
#: elimination: for the 10 x 10 of a bogie vehicle (4 right-hand sides) numpy's batched solve
#: pays ~10 us a matrix in per-matrix overhead, the engine ~1 us in all; LAPACK's blocked
#: kernels win from about 30 x 30 on.
ENGINE_SOLVE_ORDER = 24


def solve_batched(matrices: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """X (n, N, K) with matrices[i] X[i] = rhs[i] for (n, N, N) and (n, N, K) complex arrays:
    partial pivoting in the engine for N <= ENGINE_SOLVE_ORDER, else LAPACK."""
    if matrices.shape[-1] <= ENGINE_SOLVE_ORDER:
        return _core.solve(matrices=np.ascontiguousarray(matrices, dtype=complex),
                           rhs=np.ascontiguousarray(rhs, dtype=complex))
    return np.linalg.solve(matrices, rhs)


class Vehicle:
    """The base of every vehicle: receptance (Eq. 9) and the contact stiffness.

    Every vehicle also has ``mass_matrix`` (n, n), ``force_matrix`` B (n, N),
    ``static_axle_loads`` [N] (N,), ``axle_offsets`` [m] (N,), ``total_mass`` [kg],
    ``contact`` and ``length`` [m]; subclasses define the matrices.
    """

    #: names of the generalised coordinates (order of the matrices)
    degrees_of_freedom: tuple
    contact: Contact
    length: float

    # -- to be provided -------------------------------------------------------------------
    def _mass(self) -> np.ndarray:
        raise NotImplementedError

    def _force(self) -> np.ndarray:
        raise NotImplementedError

    def _stiffness(self, omega: np.ndarray) -> np.ndarray:
        """K_V at angular frequencies omega [rad/s], shape (m,) -> (m, n, n)."""
        raise NotImplementedError

    # -- public ---------------------------------------------------------------------------
    @property
    def number_of_wheelsets(self) -> int:
        """N, the number of wheel-rail forces of this vehicle."""
        return self._force().shape[1]

    def stiffness_matrix(self, frequency: ArrayLike) -> np.ndarray:
        """K_V(Omega) [N/m, N/rad, N m/rad], shape frequency.shape + (n, n); frequency [Hz], any sign."""
        f = np.asarray(frequency, dtype=float)
        if not np.all(np.isfinite(f)):
            raise ValueError("frequency must be finite [Hz]")
        w = angular_frequency(f).ravel()
        n = self._mass().shape[0]
        return self._stiffness(w).reshape(f.shape + (n, n))

    def receptance(self, frequency: ArrayLike) -> np.ndarray:
        """Sigma_W(Omega) = A (K_V - Omega^2 M_V)^-1 B (paper Eq. 9) [m/N].

        frequency [Hz], non-zero, any sign. Returns shape frequency.shape + (N, N), complex;
        entry (j, k): displacement of wheelset j (positive down) per unit downward force on
        wheelset k, wheelsets numbered from the leading one. Symmetric.
        """
        f = checked_frequencies(frequency)
        w = angular_frequency(f).ravel()
        mass, force = self._mass(), self._force()
        dynamic = self._stiffness(w) - (w * w)[:, None, None] * mass
        rhs = np.broadcast_to(force, (w.size,) + force.shape).astype(complex)
        response = solve_batched(dynamic, rhs)
        sigma = force.T @ response  # (m, N, N): the wheelsets' rows of the response
        return sigma.reshape(f.shape + (force.shape[1],) * 2)

    @property
    def contact_stiffness(self) -> np.ndarray:
        """Hertz contact stiffness k_H of each wheelset (both wheels) [N/m], leading first.

        Given, or linearised at the static axle load (:class:`railvib.HertzContact`).
        """
        if isinstance(self.contact, HertzContact):
            return self.contact.wheelset_stiffness(self.static_axle_loads)
        return np.full(self.number_of_wheelsets, float(self.contact))

    def _centred_offsets(self, lever_arms) -> np.ndarray:
        # Wheelsets placed symmetrically about the middle of the vehicle, leading first.
        return 0.5 * self.length - np.asarray(lever_arms, dtype=float)

    def _check_length(self, span: float) -> None:
        if self.length < span:
            raise ValueError(f"length [m] must be at least the wheelset span {span:g} m, got {self.length!r}")
