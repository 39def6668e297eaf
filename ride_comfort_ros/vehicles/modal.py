"""Modal analysis: natural frequencies, damping ratios, dominant DoF; hunting (critical) speed.

Eigenvalues λ of the first-order system (:func:`state_space.continuous_system`) at a speed:
natural frequency ``|λ| / 2π`` (Hz), damping ratio ``-Re λ / |λ|``. Each complex pair is
listed once (Im λ > 0); a real eigenvalue is a non-oscillatory (``oscillatory=False``) mode,
e.g. the relaxation of a massless track node. The dominant DoF of a mode is the coordinate
with the largest share of its kinetic energy ``Re(q̄_j (M q)_j) / (q^H M q)``.
"""

from dataclasses import dataclass

import numpy as np

from ride_comfort_ros.vehicles.state_space import continuous_system

_IMAGINARY_TOLERANCE = 1e-9
# A singular value of K below this fraction of the largest is a zero: K's entries are sums of
# spring rates of 1e4-1e9 N/m, round-off leaves ~1e-16 of the largest.
_RIGID_BODY_TOLERANCE = 1e-9
_PARTICIPATION = 0.01  # a coordinate is named when it carries 1 % of the free motion or more


@dataclass(frozen=True)
class Mode:
    """One mode of a vehicle model at one speed."""

    frequency_hz: float
    damping_ratio: float
    eigenvalue: complex
    dominant_dof: str
    energy_share: float
    oscillatory: bool

    def as_dict(self) -> dict:
        return {
            'frequency_hz': self.frequency_hz,
            'damping_ratio': self.damping_ratio,
            'eigenvalue': [self.eigenvalue.real, self.eigenvalue.imag],
            'dominant_dof': self.dominant_dof,
            'energy_share': self.energy_share,
            'oscillatory': self.oscillatory,
        }


def eigenvalues(model, *, speed_mps: float) -> np.ndarray:
    """All eigenvalues (1/s) of the first-order system at ``speed_mps`` (m/s)."""
    return np.linalg.eigvals(continuous_system(model, float(speed_mps), True).A)


def modes(model, *, speed_mps: float) -> list[Mode]:
    """The modes of ``model`` at ``speed_mps`` (m/s), sorted by natural frequency."""
    system = continuous_system(model, float(speed_mps), True)
    values, vectors = np.linalg.eig(system.A)
    mass, _ = model.conservative_matrices()
    heavy = ~model.massless_dofs
    result = []
    for value, vector in zip(values, vectors.T, strict=True):
        scale = max(abs(value), 1.0)
        oscillatory = value.imag > _IMAGINARY_TOLERANCE * scale
        if not oscillatory and abs(value.imag) > _IMAGINARY_TOLERANCE * scale:
            continue  # the conjugate of a listed pair
        q = system.state_to_q @ vector
        dominant, share = _dominant_dof(model, mass, heavy, q)
        magnitude = abs(value)
        damping = -value.real / magnitude if magnitude > 0 else 0.0
        result.append(Mode(float(magnitude / (2 * np.pi)), float(damping), complex(value),
                           dominant, share, bool(oscillatory)))
    return sorted(result, key=lambda mode: (not mode.oscillatory, mode.frequency_hz))


def _dominant_dof(model, mass, heavy, q):
    energy = np.real(np.conj(q) * (mass @ q))
    energy[~heavy] = 0.0
    total = energy.sum()
    if total > 1e-12 * np.abs(q).max() ** 2 * max(np.abs(mass).max(), 1.0):
        index = int(np.argmax(energy))
        return model.dof_names[index], float(energy[index] / total)
    magnitude = np.abs(q)
    index = int(np.argmax(magnitude))
    return model.dof_names[index], float(magnitude[index] ** 2 / (magnitude**2).sum())


@dataclass(frozen=True)
class RigidBodyModes:
    """Zero-frequency modes of a model: how many, and the coordinates that move in them."""

    count: int
    coordinates: tuple[str, ...]

    def as_dict(self) -> dict:
        return {'count': self.count, 'coordinates': list(self.coordinates)}

    def warning(self, vehicle: str) -> str | None:
        """One line for the user, or None without rigid-body modes."""
        if not self.count:
            return None
        return (f'{vehicle}: {self.count} rigid-body (zero-frequency) mode(s): the stiffness '
                f'matrix K does not restrain {", ".join(self.coordinates)} (a spring of zero '
                'rate, e.g. k_tyre: 0?): no spring holds them in place')


def rigid_body_modes(model, *, speed_mps: float = 1.0) -> RigidBodyModes:
    """The null space of the stiffness matrix K at ``speed_mps`` (creep stiffness included).

    A coordinate is named when its share of the null space (the diagonal of the projector
    onto it, which does not depend on the basis chosen) is at least 1 %.
    """
    _, _, stiffness, _, _ = model.matrices(speed_mps)
    _, singular, vt = np.linalg.svd(stiffness)
    free = singular <= _RIGID_BODY_TOLERANCE * max(singular.max(), 1e-300)
    if not free.any():
        return RigidBodyModes(0, ())
    basis = vt[free]  # rows: an orthonormal basis of the null space
    share = np.sum(basis * basis, axis=0) / free.sum()
    order = np.argsort(-share)
    names = tuple(model.dof_names[i] for i in order if share[i] >= _PARTICIPATION)
    return RigidBodyModes(int(free.sum()), names)


def least_damping_ratio(model, *, speed_mps: float) -> float:
    """Smallest damping ratio over all modes at ``speed_mps``; negative means unstable."""
    values = eigenvalues(model, speed_mps=speed_mps)
    return float(np.min(-values.real / np.maximum(np.abs(values), 1e-300)))


@dataclass(frozen=True)
class HuntingScan:
    """What a scan of the least damping ratio over speed found (speeds in m/s).

    ``critical_speed_mps``: the lowest speed where a mode loses its damping, or None when
    none does inside the scan, or when one is undamped already at the scan's start
    (``unstable_at_start``; ``unstable_everywhere`` when no speed of the scan is stable).
    """

    critical_speed_mps: float | None
    scan_from_mps: float
    scan_to_mps: float
    unstable_at_start: bool = False
    unstable_everywhere: bool = False

    def describe(self) -> str:
        """The finding in words, speeds in km/h (what ``modes`` prints)."""
        low, high = 3.6 * self.scan_from_mps, 3.6 * self.scan_to_mps
        if self.unstable_everywhere:
            return (f'none: unstable at every speed of the scan ({low:.1f}-{high:.0f} km/h), '
                    'a mode is undamped (a conicity or a spring near zero?)')
        if self.unstable_at_start:
            return (f'none found: unstable already at the start of the scan ({low:.1f} km/h), '
                    'below which it is not scanned')
        if self.critical_speed_mps is None:
            return f'none below {high:.0f} km/h'
        return f'{3.6 * self.critical_speed_mps:.1f} km/h'


def hunting_scan(model, speeds_mps=None, *, tolerance_mps: float = 0.01) -> HuntingScan:
    """Scan the least damping ratio over ``speeds_mps`` for the linear critical speed.

    Parameters
    ----------
    model : VehicleModel
        A rail vehicle (speed-dependent creep forces).
    speeds_mps : array_like, optional
        Increasing scan grid (m/s); default 1 to 150 m/s in 1 m/s steps. The first grid
        interval where the least damping ratio changes sign is refined by bisection.
    tolerance_mps : float, optional
        Bisection tolerance (m/s).
    """
    grid = np.arange(1.0, 151.0, 1.0) if speeds_mps is None else np.asarray(speeds_mps, float)
    if grid.ndim != 1 or grid.size < 2 or np.any(np.diff(grid) <= 0) or grid[0] <= 0:
        raise ValueError('speeds_mps: expected an increasing grid of positive speeds (m/s)')
    span = (float(grid[0]), float(grid[-1]))
    if least_damping_ratio(model, speed_mps=grid[0]) < 0.0:
        # Not a critical speed: the scan cannot say where below its start the loss began.
        everywhere = all(least_damping_ratio(model, speed_mps=v) < 0.0 for v in grid[1:])
        return HuntingScan(None, *span, unstable_at_start=True, unstable_everywhere=everywhere)
    previous = grid[0]
    for speed in grid[1:]:
        if least_damping_ratio(model, speed_mps=speed) < 0.0:
            low, high = previous, speed
            while high - low > tolerance_mps:
                middle = 0.5 * (low + high)
                if least_damping_ratio(model, speed_mps=middle) < 0.0:
                    high = middle
                else:
                    low = middle
            return HuntingScan(float(0.5 * (low + high)), *span)
        previous = speed
    return HuntingScan(None, *span)


def critical_speed(model, speeds_mps=None, *, tolerance_mps: float = 0.01) -> float | None:
    """Linear critical (hunting) speed (m/s): the lowest speed where a mode loses damping.

    As :func:`hunting_scan`, but a model undamped already at the scan's start gives the
    start (the speeds it can be trusted below are none of the scan's: callers that refuse
    speeds above it refuse them all); None if every mode stays damped over the whole grid.
    Use :func:`hunting_scan` to tell the two apart in a message.
    """
    scan = hunting_scan(model, speeds_mps, tolerance_mps=tolerance_mps)
    return scan.scan_from_mps if scan.unstable_at_start else scan.critical_speed_mps
