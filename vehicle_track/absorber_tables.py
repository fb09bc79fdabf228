"""Absorbers tuned per car group on its named bogie bounce (the paper's Tables 3 and 4).

For each reference car group the coupled system is built with the group's driving wheel on the
defect; the target is the group's named bogie bounce (:mod:`vehicle_track.named_modes`: the
group's vehicle on the equivalent track), given to :func:`vehicle_track.dva_tuning.tune_dva`
as a :class:`~vehicle_track.dva_tuning.ModalTarget` with its effective mass at each location's
connection point (bogie centre, rail under the driving wheel, sleeper nearest it); the "full"
tuning then refines the absorber on the coupled system's driving-point receptance.

Values are those of the MODEL the system is built from (a one-rail half model carries half a
bogie device: the caller converts; see ``pipeline.modes.physical_absorber_table``).

See ``docs/theory/modes_dva.md`` section 5.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from vehicle_track.absorber import Absorber
from vehicle_track.dva_tuning import (
    DvaTuning,
    ModalTarget,
    attach_absorber,
    effective_mass_stiffness,
    tune_dva,
)
from vehicle_track.frf import receptance
from vehicle_track.linearize import LinearSystem
from vehicle_track.mode_naming import CarGroup
from vehicle_track.mode_tables import EigenCache, ModesParams, system_builder
from vehicle_track.named_modes import NamedMode, named_modes

__all__ = ["DVA_LOCATIONS", "connection_row", "coupled_target", "half_model_absorber_rows",
           "half_model_absorber_table", "driving_point_frf"]

DVA_LOCATIONS = ("bogie", "rail", "sleeper")


def connection_row(system: LinearSystem, group: CarGroup, location: str) -> np.ndarray:
    """Connection row of an absorber at ``location`` for a car group: the bogie attachment
    point, the rail under the group's driving wheel, or the sleeper nearest it."""
    if location == "bogie":
        return system.body_point_row(group.bogie, group.bogie_x_m)
    x = float(system.wheel_x_m[system.wheel_index(group.wheel)])
    if location == "rail":
        return system.rail_point_row(x)
    if location == "sleeper":
        return system.sleeper_point_row(x)
    raise ValueError(f"location must be one of {DVA_LOCATIONS}, got {location!r}")


def coupled_target(system: LinearSystem, modes, index: int, connection) -> ModalTarget:
    """Mode ``index`` of the coupled system as an absorber target at ``connection``.

    Parameters
    ----------
    system : LinearSystem
    modes : vehicle_track.modal.ModalResult
        The coupled system's modes (``NamedMode.coupled_index`` indexes them).
    index : int
    connection : ndarray, shape (n,)
        Connection row of the absorber (:func:`connection_row`).

    Returns
    -------
    ModalTarget
        Natural frequency [Hz], damping ratio [-] and effective mass [kg] (with its stiffness
        [N/m]) of that mode at the connection point.
    """
    if not 0 <= index < modes.n_modes:
        raise ValueError(f"coupled mode index {index} outside [0, {modes.n_modes})")
    m_eff, k_eff = effective_mass_stiffness(system.M, system.K, modes.shapes[:, index],
                                            connection)
    return ModalTarget(float(modes.frequency_hz[index]),
                       max(float(modes.damping_ratio[index]), 0.0), float(m_eff),
                       effective_stiffness_n_per_m=float(k_eff), index=int(index))


def half_model_absorber_rows(
    build: Callable[[CarGroup], LinearSystem],
    groups: Sequence[CarGroup],
    params: ModesParams | None = None,
    *,
    progress: Callable[[int, int], None] | None = None,
    solver: str = "auto",
    locations: Sequence[str] | None = None,
    targets: dict | None = None,
) -> tuple[list[dict], dict[tuple[str, str, float], DvaTuning]]:
    """Tune absorbers per reference car group and location on its named bogie bounce (or, with
    ``params.absorber_target = "coupled_match"``, on that mode's MAC match in the coupled model).

    Parameters
    ----------
    build : callable CarGroup -> LinearSystem
        The coupled system with the group's driving wheel on the defect.
    groups : sequence of CarGroup
        Car groups; the reference ones are tuned.
    params : ModesParams, optional
        Masses (model values), tuning method, driving point, band, named-mode options
        (default ``ModesParams()``).
    progress : callable(done, total), optional
    solver : {"auto", "dense", "sparse"}
        Linear-algebra path of the receptances and split modes (same results to solver
        precision).
    locations : sequence of str, optional
        Subset of :data:`DVA_LOCATIONS` (default all).
    targets : dict, optional
        Per car group name, its coupled system and target mode, kept between calls that share
        ``build`` and the named-mode settings of ``params`` (the caller scopes it; the masses
        may differ). Default: a fresh dict.

    Returns
    -------
    rows : list of dict
        Keys: ``location``, ``car``, ``mass_kg``, ``stiffness_n_per_m``, ``damping_n_s_per_m``,
        ``mass_ratio`` [-], ``frequency_hz`` (absorber natural frequency [Hz]),
        ``peak_reduction_db`` [dB], ``outside_increase_db`` [dB], ``net_peak_change_db`` [dB],
        ``target_frequency_hz``,
        ``target_damping_ratio``, ``effective_mass_kg``, ``split_frequency_hz_1/2``,
        ``split_damping_ratio_1/2`` (see ``DvaTuning``); model values.
    designs : dict (location, car, mass_kg) -> DvaTuning
        Each with its absorber placed (``host`` = location; the bogie's name, the rail
        position of the driving wheel).
    """
    params = ModesParams() if params is None else params
    want = DVA_LOCATIONS if locations is None else tuple(locations)
    bad = [loc for loc in want if loc not in DVA_LOCATIONS]
    if bad:
        raise ValueError(f"locations must be among {DVA_LOCATIONS}, got {bad}")
    refs = [g for g in groups if g.reference]
    jobs = [(g, loc, m) for g in refs
            for loc, masses in (("bogie", params.vehicle_dva_masses_kg),
                                ("rail", params.track_dva_masses_kg),
                                ("sleeper", params.track_dva_masses_kg))
            if loc in want for m in masses]
    rows: list[dict] = []
    designs: dict[tuple[str, str, float], DvaTuning] = {}
    cache: dict[str, tuple[LinearSystem, NamedMode, object]] = {} if targets is None else targets
    for k, (g, loc, m) in enumerate(jobs):
        if g.name not in cache:
            system = build(g)
            coupled = (EigenCache().modes(system, params.mode_f_max_hz, solver)
                       if params.absorber_target == "coupled_match" else None)
            nm = named_modes(system, g, coupled=coupled, coupling=params.equivalent_track,
                             f_max_hz=params.mode_f_max_hz, labels=("bogie bounce",))
            bounce = nm["bogie bounce"]
            if coupled is not None and bounce.coupled_index < 0:
                raise ValueError(f"car group {g.name!r}: no coupled mode matches its named "
                                 "bogie bounce (modes.absorber_target = 'coupled_match')")
            cache[g.name] = (system, bounce, coupled)
        system, named, coupled = cache[g.name]
        s = connection_row(system, g, loc)
        target = (named.target(loc) if coupled is None
                  else coupled_target(system, coupled, named.coupled_index, s))
        d = tune_dva(system.M, system.C, system.K, s, m,
                     target=target,
                     driving_point=system.driving_point_row(g.wheel, params.driving_point),
                     method=params.tuning_method, band_rel=params.band_rel,
                     check_band_rel=params.check_band_rel, solver=solver)
        x_wheel = float(system.wheel_x_m[system.wheel_index(g.wheel)])
        a = d.absorber.placed(loc, body=g.bogie if loc == "bogie" else "",
                              x_m=g.bogie_x_m if loc == "bogie" else x_wheel)
        d = replace(d, absorber=a)
        designs[(loc, g.car, float(m))] = d
        rows.append({
            "location": loc, "car": g.car, "mass_kg": float(m),
            "stiffness_n_per_m": a.stiffness_n_per_m, "damping_n_s_per_m": a.damping_n_s_per_m,
            "mass_ratio": d.mass_ratio, "frequency_hz": a.natural_frequency_hz,
            "peak_reduction_db": d.peak_reduction_db,
            "outside_increase_db": d.outside_increase_db,
            "net_peak_change_db": d.net_peak_change_db,
            "target_frequency_hz": d.target_frequency_hz,
            "target_damping_ratio": d.target_damping_ratio,
            "effective_mass_kg": d.effective_mass_kg,
            "split_frequency_hz_1": d.split_frequency_hz[0],
            "split_frequency_hz_2": d.split_frequency_hz[1],
            "split_damping_ratio_1": d.split_damping_ratio[0],
            "split_damping_ratio_2": d.split_damping_ratio[1],
        })
        if progress is not None:
            progress(k + 1, len(jobs))
    return rows, designs


def half_model_absorber_table(
    vehicle,
    track_params,
    groups: Sequence[CarGroup],
    *,
    params: ModesParams | None = None,
    progress: Callable[[int, int], None] | None = None,
    solver: str = "auto",
    locations: Sequence[str] | None = None,
    targets: dict | None = None,
    **configuration,
) -> tuple[list[dict], dict[tuple[str, str, float], DvaTuning]]:
    """:func:`half_model_absorber_rows` on the systems :func:`mode_tables.system_builder`
    builds from ``vehicle``, ``track_params`` and ``**configuration`` (``contact_params``,
    ``x_defect_m``, ``sleeper_offset_m``, ``margin_m``: as for
    :func:`vehicle_track.mode_tables.mode_tables`); ``targets`` as there."""
    build = system_builder(vehicle, track_params, **configuration)
    return half_model_absorber_rows(build, groups, params, progress=progress, solver=solver,
                                    locations=locations, targets=targets)


def driving_point_frf(
    system: LinearSystem,
    group: CarGroup,
    frequency_hz: np.ndarray,
    absorber: Absorber | None = None,
    kind: str = "wheel",
    solver: str = "auto",
) -> np.ndarray:
    """Driving-point receptance at the group's driving wheel, with or without an absorber
    (the curves of the paper's Fig. 7-8).

    Parameters
    ----------
    system : LinearSystem
    group : CarGroup
    frequency_hz : ndarray, shape (n_f,)
        Frequencies [Hz].
    absorber : Absorber, optional
        Absorber (model values) attached at ``absorber.host`` ("bogie", "rail" or
        "sleeper", see :func:`connection_row`); ``None`` for the bare system.
    kind : str
        Driving point, "wheel" or "contact" (see :meth:`LinearSystem.driving_point_row`).
    solver : {"auto", "dense", "sparse"}
        Path of :func:`vehicle_track.frf.receptance` (same result to solver precision).

    Returns
    -------
    ndarray, complex, shape (n_f,)
        Receptance [m/N].
    """
    b = system.driving_point_row(group.wheel, kind)
    M, C, K = system.M, system.C, system.K
    if absorber is not None:
        M, C, K = attach_absorber(M, C, K, connection_row(system, group, absorber.host),
                                  absorber)
        b = np.concatenate([b, [0.0]])
    w = 2.0 * np.pi * np.asarray(frequency_hz, dtype=float)
    return receptance(M, C, K, w, b[:, None], method=solver)[:, :, 0] @ b
