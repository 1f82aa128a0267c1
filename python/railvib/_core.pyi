"""railvib's compiled engine (private: use the railvib package).

Type stubs for the pybind11 module railvib._core (bindings/*.cpp). Kept in step with the
bindings by tests/test_core_stubs.py: every public name, and every function's parameter names
and defaults, must match. Conventions: SI units, angular frequencies omega [rad/s]; array
arguments are anything numpy converts (they are cast to C-contiguous float64 / complex128 /
int64 arrays), 1D unless stated; results are new numpy arrays.
"""

from collections.abc import Sequence
from typing import Any, ClassVar, TypedDict

import numpy
from numpy.typing import ArrayLike, NDArray

class _IntegrationReport(TypedDict):
    """What the wavenumber integration did, one entry per load frequency."""

    step: NDArray[numpy.float64]  # wavenumber step h [rad/m] (the two-level rule: its inner part's)
    size: NDArray[numpy.uint64]  # number of cells N (the two-level rule: its inner part's)
    range: NDArray[numpy.float64]  # half-width N h / 2 [rad/m] (the two-level rule: its outer part's)
    scale: NDArray[numpy.float64]  # max |w| [m/N]
    step_error: NDArray[numpy.float64]  # [m/N]
    range_error: NDArray[numpy.float64]  # [m/N]
    outer_step: NDArray[numpy.float64]  # the two-level rule's outer step [rad/m], 0 for the plain rule
    outer_size: NDArray[numpy.uint64]  # its outer part's cells, 0 for the plain rule
    reach: NDArray[numpy.float64]  # |xi| [m] within which its outer part is added, 0 for the plain rule
    converged: list[bool]

class LayeredGround:
    def __init__(self, layers: Sequence[dict[str, float]], halfspace: dict[str, float] | None) -> None:
        """layers: list of dicts (thickness, young_modulus, poisson_ratio, density, loss_factor);
        halfspace: dict without thickness, or None for a rigid base"""
    def surface_compliance(self, kappa: ArrayLike, omega: ArrayLike) -> NDArray[numpy.complex128]:
        """G(kappa [rad/m], omega [rad/s]) [m^3/N], elementwise; +inf at kappa = omega = 0 over a half-space"""
    def surface_stiffness(self, kappa: float, omega: float) -> NDArray[numpy.complex128]:
        """2x2 surface dynamic stiffness, dofs (u_x / i, u_z) [N/m^3]"""

def dispersion_curves(
    ground: LayeredGround, omega: ArrayLike, n_modes: int, tolerance: float
) -> tuple[NDArray[numpy.float64], NDArray[numpy.int32], NDArray[numpy.float64], int]:
    """(phase_velocity (n, n_modes) [m/s] NaN where absent, mode_count (n,), cut_on (n_modes,) [rad/s],
    evaluations) of the undamped ground at omega [rad/s]"""

def dispersion_secular(ground: LayeredGround, kappa: float, omega: float) -> tuple[int, int, float]:
    """(count, sign, log_abs): the number of modes at kappa below omega and det of the sublayered global stiffness"""

class GroundUnderTrack:
    """What a track stands on (abstract: no constructor)."""

    def stiffness(self, beta: ArrayLike, omega: ArrayLike) -> NDArray[numpy.complex128]:
        """k_G(beta [rad/m], omega [rad/s]) [N/m^2], elementwise"""
    def displacement(self, beta: ArrayLike, omega: ArrayLike, y: float) -> NDArray[numpy.complex128]:
        """H(beta, y, omega) per unit line force, elementwise"""

class WinklerFoundation(GroundUnderTrack):
    def __init__(self, stiffness: float, damping: float) -> None:
        """stiffness [N/m^2] > 0, damping [N s/m^2] >= 0: k_G = stiffness + i omega damping"""

class TrackGround:
    def __init__(
        self, nodes: Sequence[dict[str, Any]], springs: Sequence[tuple[float, float, float]], ground: GroundUnderTrack
    ) -> None:
        """nodes: [{'beams': [(EI, m, eta)], 'mass': m}] from the rail down; springs: [(k, eta, m)] between them"""
    def condense(
        self, beta: ArrayLike, omega: ArrayLike
    ) -> tuple[NDArray[numpy.complex128], NDArray[numpy.complex128]]:
        """(K_R [N/m^2], T_G [-]) at pairs (beta [rad/m], omega [rad/s])"""
    def condense_on(
        self, beta: ArrayLike, omega: ArrayLike, ground_stiffness: ArrayLike
    ) -> tuple[NDArray[numpy.complex128], NDArray[numpy.complex128]]:
        """(K_R [N/m^2], T_G [-]) at pairs (beta, omega) on a given k_G [N/m^2] (no ground call)"""
    def ground_displacement(self, beta: ArrayLike, omega: ArrayLike, y: float) -> NDArray[numpy.complex128]:
        """U = T_G H [m^2/N] at pairs (beta, omega), offset y [m]"""
    def assemble(self, beta: float, omega: float, ground_stiffness: complex) -> NDArray[numpy.complex128]:
        """the uncondensed n x n dynamic stiffness [N/m^2] with k_G on the last diagonal"""
    def characteristic_wavenumber(self, Omega: float, speed: float) -> float:
        """the wavenumber [rad/m] at which the rail's integrand starts to fall as beta^-4 (sets the first grid)"""
    def rail_receptance(
        self,
        Omega: ArrayLike,
        speed: float,
        xi: ArrayLike,
        tolerance: float,
        step: float | None = None,
        size: int | None = None,
        max_size: int = 4194304,
        threads: int = 1,
        two_level: bool = True,
    ) -> tuple[NDArray[numpy.complex128], NDArray[numpy.float64], _IntegrationReport]:
        """w_R(xi) [m/N] for load angular frequencies Omega [rad/s] at speed [m/s]: (values, errors, report),
        values and errors (n_Omega, n_xi); two_level=False: the plain rule even for points far apart"""
    def ground_receptance(
        self,
        Omega: ArrayLike,
        speed: float,
        xi: ArrayLike,
        y: float,
        tolerance: float,
        step: float | None = None,
        size: int | None = None,
        max_size: int = 4194304,
        threads: int = 1,
        two_level: bool = True,
    ) -> tuple[NDArray[numpy.complex128], NDArray[numpy.float64], _IntegrationReport]:
        """w_G(xi, y) [m/N]: (values, errors, report), values and errors (n_Omega, n_xi)"""
    def rail_line(
        self,
        Omega: float,
        speed: float,
        half_length: float,
        max_spacing: float,
        tolerance: float,
        step: float | None = None,
        size: int | None = None,
        max_size: int = 4194304,
    ) -> tuple[NDArray[numpy.float64], NDArray[numpy.complex128], NDArray[numpy.float64], _IntegrationReport]:
        """w_R on the FFT grid, |xi| <= half_length: (xi, values, errors, report)"""
    def ground_line(
        self,
        Omega: float,
        speed: float,
        y: float,
        half_length: float,
        max_spacing: float,
        tolerance: float,
        step: float | None = None,
        size: int | None = None,
        max_size: int = 4194304,
    ) -> tuple[NDArray[numpy.float64], NDArray[numpy.complex128], NDArray[numpy.float64], _IntegrationReport]:
        """w_G(., y) on the FFT grid: (xi, values, errors, report)"""

class LayeredGroundUnderTrack(GroundUnderTrack):
    def __init__(self, ground: LayeredGround, half_width: float, tolerance: float) -> None:
        """a LayeredGround under a track of contact half-width b [m]; tolerance: relative accuracy of H"""
    def displacement_with_error(
        self, beta: ArrayLike, omega: ArrayLike, y: float
    ) -> tuple[NDArray[numpy.complex128], NDArray[numpy.float64]]:
        """(H [m^2/N], error bound [m^2/N]) at pairs"""

class TabulatedGroundUnderTrack(GroundUnderTrack):
    block_size: ClassVar[int]
    def __init__(
        self,
        exact: LayeredGroundUnderTrack,
        slowness: Sequence[float],
        omega_ratio: float,
        omega_min: float,
        omega_max: float,
    ) -> None:
        """H = 1/k_G tabulated on slowness nodes s = beta/omega [s/m] x geometric omega rows [rad/s], for moving loads"""
    @property
    def slowness_nodes(self) -> int: ...
    @property
    def frequency_nodes(self) -> int: ...
    @property
    def nodes_built(self) -> int: ...
    @property
    def block_count(self) -> int: ...
    def built_blocks(self) -> tuple[NDArray[numpy.int64], NDArray[numpy.complex128]]:
        """(block indices (n,), values (n, block_size)) of the nodes built so far, for saving"""
    def load_blocks(self, index: ArrayLike, values: ArrayLike) -> None:
        """blocks saved by built_blocks() (same ground, width, tolerance, grids)"""
    def kappa_tables(self) -> dict[str, NDArray[Any]]:
        """the kappa-tables of the rows with blocks still to build, for saving: a dict of arrays (rows, panels, scaled, evaluations, scalars, edges, coefficients, errors)"""
    def load_kappa_tables(
        self,
        rows: ArrayLike,
        panels: ArrayLike,
        scaled: ArrayLike,
        evaluations: ArrayLike,
        scalars: ArrayLike,
        edges: ArrayLike,
        coefficients: ArrayLike,
        errors: ArrayLike,
    ) -> None:
        """kappa-tables saved by kappa_tables() (same ground, width, tolerance, grids), for the rows that have none"""
    def interpolation_error(self, omega_low: float, omega_high: float, probes: int) -> float:
        """largest relative error of the interpolated k_G at probe points midway between nodes"""

class StripLoadIntegrals:
    def __init__(self, ground: LayeredGround, omega: float, half_width: float, tolerance: float) -> None:
        """H(beta, y, omega) at one omega [rad/s], track contact half-width b [m]"""
    def evaluate(
        self, beta: ArrayLike, offsets: ArrayLike
    ) -> tuple[NDArray[numpy.complex128], NDArray[numpy.float64], NDArray[numpy.uint64], NDArray[numpy.bool_]]:
        """(H (n_beta, n_offsets) [m^2/N], error bound (n_beta,) [m^2/N], panels, converged)"""
    def is_singular(self, beta: float) -> bool: ...
    @property
    def table_panels(self) -> int: ...
    @property
    def table_evaluations(self) -> int: ...
    @property
    def table_relative_error(self) -> float: ...
    @property
    def table_end(self) -> float: ...
    @property
    def table_edges(self) -> list[float]: ...

class ThinLayerModel:
    def __init__(
        self,
        ground: LayeredGround,
        omega: float,
        element_order: int = 2,
        sublayers_per_wavelength: float = 12.0,
        max_wavenumber: float = 0.0,
        evanescent_reach: float = 4.0,
        halfspace_buffer: float = 0.25,
        pml_depth: float = 2.0,
        pml_stretch: float = 1.0,
        max_sublayers: int = 4000,
        pml_reach: float = 2.0,
        pml_density: float = 0.7,
    ) -> None:
        """Thin-layer model of a _core.LayeredGround at omega [rad/s]; the modes are computed here"""
    def surface_compliance(self, kappa: ArrayLike) -> NDArray[numpy.complex128]:
        """G(kappa [rad/m]) [m^3/N] by modal superposition, elementwise"""
    def surface_flexibility(self, kappa: float) -> NDArray[numpy.complex128]:
        """2x2 surface flexibility, dofs (u_x / i, u_z) [m^3/N]"""
    def dynamic_stiffness(self, kappa: float) -> NDArray[numpy.complex128]:
        """assembled A kappa^2 + B kappa + G - omega^2 M, dofs (U_0..U_n-1, W_0..W_n-1)"""
    @property
    def omega(self) -> float: ...
    @property
    def nodes(self) -> int: ...
    @property
    def modal_error(self) -> float: ...
    @property
    def squared_wavenumbers(self) -> NDArray[numpy.complex128]: ...
    @property
    def modal_wavenumbers(self) -> NDArray[numpy.complex128]: ...
    @property
    def surface_residues(self) -> NDArray[numpy.complex128]: ...
    @property
    def pml_fraction(self) -> NDArray[numpy.float64]: ...
    @property
    def surface_share(self) -> NDArray[numpy.float64]: ...
    @property
    def sublayer_thicknesses(self) -> NDArray[numpy.complex128]: ...
    @property
    def sublayer_top_depths(self) -> NDArray[numpy.float64]: ...
    @property
    def sublayer_in_pml(self) -> list[bool]: ...

def coupling_matrices(
    omega: ArrayLike,
    speed: float,
    positions: ArrayLike,
    distance_index: ArrayLike,
    contact_compliance: ArrayLike,
    blocks: Sequence[tuple[int, ArrayLike]],
    table_frequency: ArrayLike,
    table: ArrayLike,
    table_breaks: ArrayLike = ...,
) -> tuple[NDArray[numpy.complex128], NDArray[numpy.complex128]]:
    """(C (n_omega, M, M), e (n_omega, M)): Sigma_T + Sigma_R + diag(1/k_H) and exp(-i Omega a / c) (Eq. 22);
    distance_index (M, M), blocks [(first axle, (n_omega, k, k))], table (n_table_frequency, n_distances);
    table_breaks [Hz] (none by default): where w_R jumps, the table interpolated within the pieces between them"""

def reduced_forces(
    omega: ArrayLike,
    speed: float,
    positions: ArrayLike,
    distance_index: ArrayLike,
    contact_compliance: ArrayLike,
    blocks: Sequence[tuple[int, ArrayLike]],
    table_frequency: ArrayLike,
    table: ArrayLike,
    table_breaks: ArrayLike = ...,
) -> NDArray[numpy.complex128]:
    """Q (n_omega, M) = -e o C^-1 conj(e), C and e as coupling_matrices (the reduced wheel-rail forces)"""

def interpolated_observation_forces(
    inverses: ArrayLike,
    first: ArrayLike,
    weights: ArrayLike,
    omega: ArrayLike,
    wavenumber: ArrayLike,
    positions: ArrayLike,
) -> NDArray[numpy.complex128]:
    """Q~ (n, M) = -conj(e*) o C^-T e*, e*_l = exp(-i beta*_i a_l), C^-T(|omega_i|) = sum_a weights[i, a] inverses[first[i] + a]^T (C^-1 on a grid), conjugated for omega_i < 0: the forces as the ground at a fixed point sees them"""

def solve(matrices: ArrayLike, rhs: ArrayLike) -> NDArray[numpy.complex128]:
    """X (n, N, K) solving matrices[i] X[i] = rhs[i] (partial pivoting; small N, where a batched LAPACK call pays more per matrix than for the arithmetic)"""

# Ctrl-C and progress (bindings/interruptible.hpp): every long call runs under an interrupt
# hook that, on the main thread every ~50 ms, runs Python's signal handlers and the callback.
def set_stop_all(stop: bool) -> None:
    """stop (True) every engine call of every thread at its next check, until set back to False"""

def set_progress_callback(callback: Any) -> None:
    """callback(unit, done, planned), called on the main thread every ~50 ms while an engine call counts work
    (unit: 'load frequencies' or 'table blocks'); None for none"""

def progress_callback() -> Any:
    """the callback set, or None"""
