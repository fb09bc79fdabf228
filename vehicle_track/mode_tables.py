"""Mode tables of a vehicle on a track: every coupled mode, and the named modes (paper Table 2).

For each reference car group (``CarGroup.reference``) the coupled vehicle/track system is
linearized with the group's driving wheel on the defect (the group's *configuration*). In each
configuration:

* every mode of the coupled FE model below ``mode_f_max_hz`` is listed and named by the shape
  rule of :mod:`vehicle_track.mode_naming` (``"track"`` when the vehicle holds less than
  ``min_vehicle_energy_fraction`` of its kinetic energy);
* the group's named modes come from :mod:`vehicle_track.named_modes` (the group's vehicle on
  the equivalent track, matched to the coupled modes by MAC).

:class:`ModesParams` is the case section ``[modes]`` (these tables and the absorber tuning of
:mod:`vehicle_track.absorber_tables`). Eigen-solutions can be shared between calls through an
explicit :class:`EigenCache`.

See ``docs/theory/modes_dva.md``.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from railvib_common.fields import quantity
from vehicle_track.equivalent_track import COUPLINGS
from vehicle_track.linearize import LinearSystem, linearize_on_track
from vehicle_track.modal import ModalResult, damped_modes
from vehicle_track.mode_naming import NAMED_LABELS, CarGroup, name_mode
from vehicle_track.named_modes import NamedMode, named_modes

__all__ = ["ModesParams", "EigenCache", "system_builder", "coupled_mode_rows", "ModeTables",
           "mode_tables", "named_mode_rows"]


@dataclass(frozen=True)
class ModesParams:
    """Options of the modal analysis and absorber tuning (case section ``[modes]``).

    Parameters
    ----------
    vehicle_dva_masses_kg : tuple of float
        Absorber masses tried on the bogie [kg] (paper: 100, 200).
    track_dva_masses_kg : tuple of float
        Absorber masses tried on the rail and on the sleeper [kg] (paper: 100, 200, 1000).
    tuning_method : str
        ``"full"`` (default: the modal optimum refined by minimax of the full driving-point
        receptance in the target's lobe), ``"modal"`` (the paper's modal procedure: minimax of
        the two-DOF modal model with the target mode's damping) or ``"den_hartog"`` (closed
        form, undamped primary).
    driving_point : str
        ``"wheel"``: unit force on the motor wheel (tread) DOF, response there;
        ``"contact"``: equal and opposite unit forces on wheel and rail (the contact force),
        response the wheel-minus-rail displacement.
    band_rel : float
        Peaks are compared in ``[f_n / (1 + band_rel), f_n (1 + band_rel)]`` [-].
    check_band_rel : float
        The absorber's side effects (a split peak pushed out of the target's lobe, a raised
        neighbouring peak) are measured and penalized in
        ``[f_n / (1 + check_band_rel), f_n (1 + check_band_rel)]`` [-], ``>= band_rel``.
    mode_f_max_hz : float
        Highest natural frequency listed in the mode tables [Hz].
    min_vehicle_energy_fraction : float
        A coupled mode in which the vehicle holds less than this share of the kinetic energy
        is labelled ``"track"`` [-].
    absorber_target : str
        What the absorbers are tuned on: ``"named"`` (default: the car group's named bogie
        bounce, the vehicle on the equivalent track, as the paper's Table 2 modes) or
        ``"coupled_match"`` (the coupled vehicle/track model's mode that matches it by MAC:
        where the coupled driving-point FRF peaks; see ``benchmarks/absorber_target.py``).
    equivalent_track : str
        Equivalent track of the named modes: ``"matrix"`` (track + contact dynamic stiffness
        matrix at the group's wheels) or ``"point"`` (each wheel on its point receptance).
    """

    vehicle_dva_masses_kg: tuple[float, ...] = quantity(
        (100.0, 200.0), "kg", "DVA masses on bogie", min=0.0, min_inclusive=False)
    track_dva_masses_kg: tuple[float, ...] = quantity(
        (100.0, 200.0, 1000.0), "kg", "DVA masses on rail and sleeper", min=0.0,
        min_inclusive=False)
    tuning_method: str = quantity(
        "full", None, "DVA tuning rule", choices=("full", "modal", "den_hartog"))
    driving_point: str = quantity(
        "wheel", None,
        "ASSUMPTION: paper's 'FRF at the motorized wheel' read as force on the wheel",
        choices=("wheel", "contact"))
    band_rel: float = quantity(
        0.35, "-", "relative half-width of the band where FRF peaks are compared", min=0.0,
        min_inclusive=False, max=2.0)
    check_band_rel: float = quantity(
        1.0, "-", "relative half-width of the band where the absorber's side effects on the FRF "
        "are measured and penalized (default: an octave either side of the target)", min=0.0,
        min_inclusive=False, max=4.0)
    mode_f_max_hz: float = quantity(
        200.0, "Hz", "highest frequency in the mode tables", min=0.0, min_inclusive=False)
    min_vehicle_energy_fraction: float = quantity(
        0.25, "-",
        "ASSUMPTION (labelling convention): a coupled mode with a smaller vehicle share of kinetic"
        " energy is a 'track' mode", min=0.0, max=1.0)
    absorber_target: str = quantity(
        "named", None,
        "absorber target: the named bogie bounce on the equivalent track, or its MAC match in "
        "the coupled vehicle/track model", choices=("named", "coupled_match"))
    equivalent_track: str = quantity(
        "matrix", None,
        "named modes: track + contact dynamic stiffness matrix at the car group's wheels, or each "
        "wheel on its point receptance", choices=COUPLINGS)

    def problems(self) -> list[tuple[str, str]]:
        """Cross-field checks: (field name, message) per problem; [] when consistent."""
        out = []
        if self.check_band_rel < self.band_rel:
            out.append(("check_band_rel", f"{self.check_band_rel} [-] is narrower than band_rel ="
                        f" {self.band_rel} [-]; expected check_band_rel >= band_rel"))
        if not self.vehicle_dva_masses_kg and not self.track_dva_masses_kg:
            out.append(("vehicle_dva_masses_kg", "no absorber mass given at all"))
        for name in ("vehicle_dva_masses_kg", "track_dva_masses_kg"):
            if any(not m > 0 for m in getattr(self, name)):
                out.append((name, "absorber masses must be > 0 kg"))
        return out


class EigenCache:
    """Explicit memo of coupled-system eigen-solutions, keyed by the matrices' bytes.

    Pass one instance to the table functions of a run so that the mode tables and every
    absorber tuning of the same system compute its modes once. Holds at most ``max_entries``
    solutions (oldest dropped); returns copies.

    Parameters
    ----------
    max_entries : int
    """

    def __init__(self, max_entries: int = 8):
        self.max_entries = int(max_entries)
        self._store: dict[tuple, ModalResult] = {}

    def __len__(self) -> int:
        return len(self._store)

    @staticmethod
    def _key(system: LinearSystem, f_max_hz: float, solver: str) -> tuple:
        h = hashlib.sha1()
        for A in (system.M, system.C, system.K):
            a = A.tocsr() if hasattr(A, "tocsr") else np.asarray(A)
            for part in ((a.data, a.indices, a.indptr) if hasattr(a, "indptr") else (a,)):
                p = np.ascontiguousarray(part)
                h.update(str((p.shape, p.dtype.str)).encode())
                h.update(p.tobytes())
        return (h.hexdigest(), float(f_max_hz), solver)

    def modes(self, system: LinearSystem, f_max_hz: float, solver: str = "auto") -> ModalResult:
        """``damped_modes`` of ``system`` up to ``f_max_hz`` [Hz], computed once."""
        key = self._key(system, f_max_hz, solver)
        md = self._store.get(key)
        if md is None:
            md = damped_modes(system.M, system.C, system.K, f_max_hz=f_max_hz, method=solver)
            if len(self._store) >= self.max_entries:
                self._store.pop(next(iter(self._store)))
            self._store[key] = md
        return ModalResult(md.eigenvalues.copy(), md.frequency_hz.copy(),
                           md.damped_frequency_hz.copy(), md.damping_ratio.copy(),
                           md.shapes.copy(), md.n_overdamped)


def system_builder(
    vehicle,
    track_params,
    *,
    contact_params=None,
    x_defect_m: float = 0.0,
    sleeper_offset_m: float = 0.0,
    margin_m: float | None = None,
) -> Callable[[CarGroup], LinearSystem]:
    """A function giving, for a car group, the coupled system with its driving wheel on the
    defect (:func:`vehicle_track.linearize.linearize_on_track`).

    Parameters
    ----------
    vehicle : vehicle_track.vehicle.VehicleDescription
    track_params : vehicle_track.track.TrackParams
    contact_params : vehicle_track.contact.ContactParams, optional
    x_defect_m, sleeper_offset_m : float
        Defect position [m] and sleeper offset from it [m] (as in ``SimulationParams``).
    margin_m : float, optional
        Modal track beyond the outer wheels [m] (default: end zone + 3 bays).
    """
    from vehicle_track.contact import hertz_constant
    from vehicle_track.vehicle import assemble

    vm = assemble(vehicle)
    ch = hertz_constant(vm.wheel_radius_m, contact_params)

    def build(group: CarGroup) -> LinearSystem:
        return linearize_on_track(vm, track_params, group.wheel, x_defect_m, ch,
                                  margin_m=margin_m, sleeper_offset_m=sleeper_offset_m)

    return build


def coupled_mode_rows(
    system: LinearSystem,
    modes: ModalResult,
    groups: Sequence[CarGroup],
    *,
    f_max_hz: float = 200.0,
    min_vehicle_energy_fraction: float = 0.25,
) -> list[dict]:
    """Every mode of a coupled system below ``f_max_hz``, named by shape.

    Returns
    -------
    list of dict
        Keys: ``index`` (in ``modes``), ``frequency_hz`` (undamped natural frequency [Hz]),
        ``damping_ratio`` [-], ``label``, ``car``, ``group`` (the car group moving most),
        ``vehicle_energy_fraction`` [-], ``rigid_fraction`` [-] (bogie unit, see
        :mod:`vehicle_track.mode_naming`).
    """
    desc = system.vehicle.description
    labels = system.vehicle.full_dof_labels
    rows = []
    for j in range(modes.n_modes):
        if modes.frequency_hz[j] > f_max_hz:
            continue
        psi = modes.shapes[:, j]
        vf = system.vehicle_energy_fraction(psi)
        m = name_mode(desc, labels, system.vehicle_shape_full(psi), groups,
                      vehicle_energy_fraction=vf,
                      min_vehicle_energy_fraction=min_vehicle_energy_fraction)
        rows.append({"index": j, "frequency_hz": float(modes.frequency_hz[j]),
                     "damping_ratio": float(modes.damping_ratio[j]), "label": m.label,
                     "car": m.car, "group": m.group, "vehicle_energy_fraction": vf,
                     "rigid_fraction": m.rigid_fraction})
    return rows


@dataclass(frozen=True)
class ModeTables:
    """Result of :func:`mode_tables`.

    Parameters
    ----------
    coupled : list of dict
        :func:`coupled_mode_rows` of every configuration, plus ``configuration`` (the
        reference group whose driving wheel is on the defect) and ``named`` (the label of the
        named mode this coupled mode matches, ``""`` if none).
    named : list of NamedMode
        One per (reference group, label of :data:`NAMED_LABELS`), in group then label order.
    """

    coupled: list[dict]
    named: list[NamedMode]


def mode_tables(
    vehicle,
    track_params,
    groups: Sequence[CarGroup],
    *,
    params: ModesParams | None = None,
    solver: str = "auto",
    cache: EigenCache | None = None,
    **configuration,
) -> ModeTables:
    """Coupled and named modes of a vehicle on a track, one configuration per reference group.

    Parameters
    ----------
    vehicle : vehicle_track.vehicle.VehicleDescription
    track_params : vehicle_track.track.TrackParams
    groups : sequence of CarGroup
        Every car group (all name the coupled modes; the reference ones get configurations
        and named modes).
    params : ModesParams, optional
        Default ``ModesParams()``.
    solver : {"auto", "dense", "sparse"}
        Eigen-solution path of the coupled modes (:func:`vehicle_track.modal.damped_modes`).
    cache : EigenCache, optional
        Shares the coupled eigen-solutions with other calls.
    **configuration
        ``contact_params``, ``x_defect_m``, ``sleeper_offset_m``, ``margin_m`` of
        :func:`system_builder` (where the car groups' driving wheels stand).

    Returns
    -------
    ModeTables
    """
    params = ModesParams() if params is None else params
    build = system_builder(vehicle, track_params, **configuration)
    cache = cache if cache is not None else EigenCache()
    coupled: list[dict] = []
    named: list[NamedMode] = []
    for g in groups:
        if not g.reference:
            continue
        system = build(g)
        md = cache.modes(system, params.mode_f_max_hz, solver)
        nm = named_modes(system, g, coupled=md, coupling=params.equivalent_track,
                         f_max_hz=params.mode_f_max_hz)
        matched = {m.coupled_index: lab for lab, m in nm.items() if m.found}
        for r in coupled_mode_rows(system, md, groups, f_max_hz=params.mode_f_max_hz,
                                   min_vehicle_energy_fraction=params.min_vehicle_energy_fraction):
            coupled.append({"configuration": g.name, "named": matched.get(r["index"], ""), **r})
        named += [nm[lab] for lab in NAMED_LABELS]
    return ModeTables(coupled=coupled, named=named)


def named_mode_rows(named: Sequence[NamedMode]) -> list[dict]:
    """Table rows of named modes.

    Returns
    -------
    list of dict
        Keys: ``car``, ``group``, ``label``, ``frequency_hz`` [Hz], ``damping_ratio`` [-],
        ``effective_mass_kg`` (at the bogie absorber point [kg]), ``vehicle_energy_fraction``
        [-], ``mac`` [-], ``coupled_frequency_hz`` [Hz], ``coupled_damping_ratio`` [-].
    """
    return [{"car": m.car, "group": m.group, "label": m.label, "frequency_hz": m.frequency_hz,
             "damping_ratio": m.damping_ratio, "effective_mass_kg": m.effective_mass_kg("bogie"),
             "vehicle_energy_fraction": m.vehicle_energy_fraction, "mac": m.mac,
             "coupled_frequency_hz": m.coupled_frequency_hz,
             "coupled_damping_ratio": m.coupled_damping_ratio} for m in named]
