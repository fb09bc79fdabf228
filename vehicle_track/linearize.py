"""Coupled vehicle/track linear system about static equilibrium.

The vehicle (``vehicle.assemble``: any data-driven multibody description) and the track
(rail beam FE on discrete supports: any model exposing sparse M, C, K, the rail deflection row
at a position and the sleeper DOF under it) are coupled at every wheel by the Hertz contact
linearized at the static wheel load ``F0``:

    F = C_H delta^(3/2)   =>   k_H = dF/d delta = 1.5 C_H^(2/3) F0^(1/3)

(:func:`vehicle_track.contact.hertz_linear_stiffness`). The contact spring acts on the relative
displacement ``z_wheel - w_rail(x_wheel)``, where the rail deflection under the wheel comes from
the beam shape functions (``rail_row``). The matrices stay sparse (vehicle block dense and
small, track banded): the result, a :class:`LinearSystem`, feeds the sparse paths of
:mod:`vehicle_track.modal`, :mod:`vehicle_track.frf` and :mod:`vehicle_track.dva_tuning`.

See ``docs/theory/modes_dva.md`` section 1.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from vehicle_track.absorber import Absorber
from vehicle_track.contact import hertz_linear_stiffness
from vehicle_track.dva_tuning import attach_absorber
from vehicle_track.vehicle import VehicleMatrices, static_equilibrium

__all__ = ["TrackModel", "LinearSystem", "linearize", "track_model", "linearize_on_track",
           "default_margin_m",
           "with_absorber"]


@dataclass(frozen=True)
class TrackModel:
    """What the coupling needs from a track model (adapter over ``track.py``).

    Parameters
    ----------
    mass, damping, stiffness : sparse or ndarray, shape (n_t, n_t)
        Track matrices [kg], [N s/m], [N/m], DOFs positive upward like the vehicle's.
    rail_row : callable x_m -> ndarray (n_t,)
        Row ``r`` with rail deflection ``w(x) = r @ u`` (beam shape functions) [-].
    sleeper_dof : callable x_m -> int
        Index of the vertical DOF of the sleeper nearest to ``x_m``.
    dof_labels : tuple of str
        Labels of the track DOFs.
    x_range_m : tuple of float
        Extent of the rail [m]; wheels must lie inside.
    """

    mass: object
    damping: object
    stiffness: object
    rail_row: Callable[[float], np.ndarray]
    sleeper_dof: Callable[[float], int]
    dof_labels: tuple[str, ...]
    x_range_m: tuple[float, float]

    @property
    def n_dof(self) -> int:
        return int(self.mass.shape[0])


@dataclass(frozen=True)
class LinearSystem:
    """Linearized coupled vehicle/track system (vehicle DOFs first, then track, then DVAs).

    Parameters
    ----------
    M, C, K : scipy.sparse.csr_array, shape (n, n)
        Mass [kg, kg m^2], damping [N s/m], stiffness [N/m] of the coupled system.
    dof_labels : tuple of str
        ``"vehicle:<body>.z"``, ``"vehicle:<body>.theta"``, ``"track:<label>"``,
        ``"dva:<name>"``.
    n_vehicle, n_track : int
        Numbers of independent vehicle DOFs and of track DOFs.
    wheel_labels : tuple of str
        Wheel names, in the vehicle's order.
    wheel_x_m : ndarray, shape (n_wheels,)
        Wheel positions on the track [m].
    wheel_loads_n : ndarray, shape (n_wheels,)
        Static wheel loads used for the linearization [N].
    contact_stiffness_n_per_m : ndarray, shape (n_wheels,)
        Linearized Hertz stiffness ``k_H`` per wheel [N/m].
    wheel_rows, rail_rows : ndarray, shape (n_wheels, n)
        Wheel-centre displacement and rail deflection under each wheel as rows over the
        coupled DOFs [-].
    vehicle : VehicleMatrices
        The assembled vehicle (body point rows, constraint transform).
    track : TrackModel
        The track used.
    vehicle_offset_m : float
        Track position of the vehicle-frame origin [m].
    """

    M: sp.csr_array
    C: sp.csr_array
    K: sp.csr_array
    dof_labels: tuple[str, ...]
    n_vehicle: int
    n_track: int
    wheel_labels: tuple[str, ...]
    wheel_x_m: np.ndarray
    wheel_loads_n: np.ndarray
    contact_stiffness_n_per_m: np.ndarray
    wheel_rows: np.ndarray
    rail_rows: np.ndarray
    vehicle: VehicleMatrices
    track: TrackModel
    vehicle_offset_m: float

    @property
    def n_dof(self) -> int:
        return int(self.M.shape[0])

    def _pad(self, row: np.ndarray, start: int) -> np.ndarray:
        out = np.zeros(self.n_dof)
        out[start : start + row.size] = row
        return out

    def body_point_row(self, body: str, x_m: float) -> np.ndarray:
        """Row giving the vertical displacement of a vehicle body point (vehicle frame x) [-]."""
        return self._pad(self.vehicle.point_row(body, x_m), 0)

    def rail_point_row(self, x_m: float) -> np.ndarray:
        """Row giving the rail deflection at track position ``x_m`` [-]."""
        self._check_on_track(x_m)
        return self._pad(np.asarray(self.track.rail_row(x_m), dtype=float), self.n_vehicle)

    def sleeper_point_row(self, x_m: float) -> np.ndarray:
        """Row selecting the vertical DOF of the sleeper nearest to track position ``x_m``."""
        self._check_on_track(x_m)
        r = np.zeros(self.n_dof)
        r[self.n_vehicle + int(self.track.sleeper_dof(x_m))] = 1.0
        return r

    def wheel_index(self, wheel: str) -> int:
        """Index of a wheel by name."""
        try:
            return self.wheel_labels.index(wheel)
        except ValueError:
            raise ValueError(f"wheel {wheel!r} not in {self.wheel_labels}") from None

    def driving_point_row(self, wheel: str, kind: str = "wheel") -> np.ndarray:
        """Load/observation vector of the driving point at a wheel.

        ``kind="wheel"``: the wheel-centre DOF row; ``kind="contact"``: wheel minus rail.
        """
        i = self.wheel_index(wheel)
        if kind == "wheel":
            return self.wheel_rows[i].copy()
        if kind == "contact":
            return self.wheel_rows[i] - self.rail_rows[i]
        raise ValueError(f"driving point kind must be 'wheel' or 'contact', got {kind!r}")

    def vehicle_shape_full(self, shape: np.ndarray) -> np.ndarray:
        """Motion of every vehicle body DOF (``vehicle.full_dof_labels``) in a system shape."""
        return self.vehicle.transform @ np.asarray(shape)[: self.n_vehicle]

    def vehicle_energy_fraction(self, shape: np.ndarray) -> float:
        """Share of a shape's kinetic energy ``psi^H M psi`` in the vehicle DOFs [-]."""
        psi = np.asarray(shape)
        tot = float(np.real(np.vdot(psi, self.M @ psi)))
        v = psi[: self.n_vehicle]
        ev = float(np.real(np.vdot(v, self.vehicle.mass @ v)))
        return ev / tot if tot > 0 else 0.0

    def _check_on_track(self, x_m: float) -> None:
        lo, hi = self.track.x_range_m
        if not lo <= x_m <= hi:
            raise ValueError(f"position {x_m} m outside the track [{lo}, {hi}] m")


def linearize(
    vehicle: VehicleMatrices,
    track: TrackModel,
    vehicle_offset_m: float,
    hertz_constant_n_per_m1_5,
    *,
    wheel_loads_n: np.ndarray | None = None,
) -> LinearSystem:
    """Couple a vehicle and a track through linearized Hertz springs at the wheels.

    Parameters
    ----------
    vehicle : VehicleMatrices
        From ``vehicle.assemble``.
    track : TrackModel
        Track matrices and rail/sleeper rows (see :class:`TrackModel`).
    vehicle_offset_m : float
        Track position of the vehicle-frame origin: wheel ``i`` stands at
        ``vehicle_offset_m + vehicle.wheel_x_m[i]`` [m].
    hertz_constant_n_per_m1_5 : float or ndarray (n_wheels,)
        Hertz constant ``C_H`` of each wheel/rail contact [N/m^1.5].
    wheel_loads_n : ndarray (n_wheels,), optional
        Static wheel loads [N], > 0; default: the vehicle's static equilibrium on rigid
        supports (``vehicle.static_equilibrium``).

    Returns
    -------
    LinearSystem
    """
    nv = vehicle.n_dof
    nt = track.n_dof
    n = nv + nt
    nw = len(vehicle.wheel_labels)
    if wheel_loads_n is None:
        wheel_loads_n = static_equilibrium(vehicle).wheel_loads_n
    f0 = np.broadcast_to(np.asarray(wheel_loads_n, dtype=float), (nw,)).copy()
    if not np.all(f0 > 0):
        raise ValueError(f"wheel_loads_n must be > 0 [N] (every wheel in contact), got {f0}")
    ch = np.broadcast_to(np.asarray(hertz_constant_n_per_m1_5, dtype=float), (nw,))
    if not np.all(ch > 0):
        raise ValueError(f"hertz_constant_n_per_m1_5 must be > 0 [N/m^1.5], got {ch}")
    kh = np.asarray(hertz_linear_stiffness(f0, ch), dtype=float)
    x_w = vehicle_offset_m + np.asarray(vehicle.wheel_x_m, dtype=float)
    lo, hi = track.x_range_m
    if np.any(x_w < lo) or np.any(x_w > hi):
        raise ValueError(
            f"wheels at {x_w.round(3).tolist()} m are not all on the track [{lo}, {hi}] m; "
            "lengthen the track or change vehicle_offset_m"
        )
    wheel_rows = np.zeros((nw, n))
    rail_rows = np.zeros((nw, n))
    wheel_rows[:, :nv] = vehicle.wheel_rows
    for i in range(nw):
        rail_rows[i, nv:] = np.asarray(track.rail_row(float(x_w[i])), dtype=float)
    D = sp.csr_array(wheel_rows - rail_rows)  # contact compression rows, wheel minus rail
    M = sp.block_diag([sp.csr_array(vehicle.mass), sp.csr_array(track.mass)], format="csr")
    C = sp.block_diag([sp.csr_array(vehicle.damping), sp.csr_array(track.damping)], format="csr")
    K = sp.block_diag([sp.csr_array(vehicle.stiffness), sp.csr_array(track.stiffness)],
                      format="csr") + sp.csr_array(D.T @ sp.diags_array(kh) @ D)
    labels = tuple(f"vehicle:{s}" for s in vehicle.dof_labels) + tuple(
        f"track:{s}" for s in track.dof_labels
    )
    return LinearSystem(
        M=sp.csr_array(M),
        C=sp.csr_array(C),
        K=sp.csr_array(K),
        dof_labels=labels,
        n_vehicle=nv,
        n_track=nt,
        wheel_labels=tuple(vehicle.wheel_labels),
        wheel_x_m=x_w,
        wheel_loads_n=f0,
        contact_stiffness_n_per_m=kh,
        wheel_rows=wheel_rows,
        rail_rows=rail_rows,
        vehicle=vehicle,
        track=track,
        vehicle_offset_m=float(vehicle_offset_m),
    )


def with_absorber(
    system: LinearSystem,
    connection: np.ndarray,
    absorber: Absorber,
) -> LinearSystem:
    """The system with an absorber attached at the point ``connection @ x`` (new last DOF).

    Use ``system.body_point_row(bogie, x)``, ``system.rail_point_row(x)`` or
    ``system.sleeper_point_row(x)`` as ``connection`` for an absorber on a bogie, on the rail
    at ``x`` or on the sleeper under ``x``.

    Parameters
    ----------
    system : LinearSystem
    connection : ndarray, shape (n,)
        Connection row [-].
    absorber : Absorber
        Mass [kg], stiffness [N/m], damping [N s/m]; its ``name`` labels the new DOF
        (``"dva:<name>"``, ``"dva:dva"`` when empty).

    Returns
    -------
    LinearSystem
        Same fields; rows padded with a zero for the new DOF.
    """
    M2, C2, K2 = attach_absorber(system.M, system.C, system.K, connection, absorber)
    name = absorber.name or "dva"

    def pad(R):
        return np.hstack([R, np.zeros((R.shape[0], 1))])

    return replace(
        system,
        M=sp.csr_array(M2),
        C=sp.csr_array(C2),
        K=sp.csr_array(K2),
        dof_labels=system.dof_labels + (f"dva:{name}",),
        wheel_rows=pad(system.wheel_rows),
        rail_rows=pad(system.rail_rows),
    )


def track_model(track) -> TrackModel:
    """Adapter from :class:`vehicle_track.track.Track` to :class:`TrackModel` (sparse kept).

    Parameters
    ----------
    track : vehicle_track.track.Track

    Returns
    -------
    TrackModel
    """
    sx = np.asarray(track.sleeper_x_m, dtype=float)
    sd = np.asarray(track.sleeper_dofs, dtype=int)

    def sleeper_dof(x_m: float) -> int:
        return int(sd[int(np.argmin(np.abs(sx - x_m)))])

    return TrackModel(
        mass=sp.csr_array(track.mass),
        damping=sp.csr_array(track.damping),
        stiffness=sp.csr_array(track.stiffness),
        rail_row=track.rail_row,
        sleeper_dof=sleeper_dof,
        dof_labels=tuple(track.dof_labels),
        x_range_m=(float(track.x_start_m), float(track.x_end_m)),
    )


def default_margin_m(track_params) -> float:
    """Default modal track beyond the outer wheels [m]: the absorbing end zone plus 3 sleeper
    bays, so that no wheel stands in the graded end dampers."""
    return float(track_params.end_zone_length_m) + 3 * float(track_params.sleeper_spacing_m)


def linearize_on_track(
    vehicle: VehicleMatrices,
    track_params,
    wheel: str,
    x_wheel_m: float,
    hertz_constant_n_per_m1_5,
    *,
    margin_m: float | None = None,
    sleeper_offset_m: float = 0.0,
    wheel_loads_n: np.ndarray | None = None,
) -> LinearSystem:
    """Build a track long enough for the vehicle and linearize with ``wheel`` at ``x_wheel_m``.

    The rail runs from a sleeper ``margin_m`` behind the rear wheel to ``margin_m`` ahead of
    the front wheel (default margin: the track's absorbing end-zone length plus 3 sleeper
    bays, so that no wheel stands in the graded end dampers); a sleeper sits at
    ``x_wheel_m + sleeper_offset_m`` (use ``SimulationParams.sleeper_offset_m`` to match the
    time-domain model; "the sleeper under the defect" is the one nearest the wheel).

    Parameters
    ----------
    vehicle : VehicleMatrices
    track_params : vehicle_track.track.TrackParams
    wheel : str
        Name of the wheel placed at ``x_wheel_m``.
    x_wheel_m : float
        Track position of that wheel (the defect) [m].
    hertz_constant_n_per_m1_5 : float or ndarray (n_wheels,)
        ``C_H`` per wheel [N/m^1.5] (e.g. ``contact.hertz_constant(vehicle.wheel_radius_m)``).
    margin_m : float, optional
        Track beyond the outer wheels [m].
    sleeper_offset_m : float
        A sleeper sits at ``x_wheel_m + sleeper_offset_m`` [m].
    wheel_loads_n : ndarray, optional
        See :func:`linearize`.

    Returns
    -------
    LinearSystem
    """
    from vehicle_track.track import build_track

    names = list(vehicle.wheel_labels)
    if wheel not in names:
        raise ValueError(f"wheel {wheel!r} not in {vehicle.wheel_labels}")
    bay = float(track_params.sleeper_spacing_m)
    if margin_m is None:
        margin_m = default_margin_m(track_params)
    offset = x_wheel_m - float(vehicle.wheel_x_m[names.index(wheel)])
    x_lo = offset + float(np.min(vehicle.wheel_x_m)) - margin_m
    x_hi = offset + float(np.max(vehicle.wheel_x_m)) + margin_m
    x_ref = x_wheel_m + float(sleeper_offset_m)
    n_back = int(np.ceil((x_ref - x_lo) / bay))
    n_fwd = int(np.ceil((x_hi - x_ref) / bay))
    x_start = x_ref - n_back * bay
    tr = build_track(track_params, x_start, n_back + n_fwd + 1)
    return linearize(vehicle, track_model(tr), offset, hertz_constant_n_per_m1_5,
                     wheel_loads_n=wheel_loads_n)
