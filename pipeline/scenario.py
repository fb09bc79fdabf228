"""One scenario of a tram case, evaluated: the chain behind ``run``, ``sweep`` and ``optimize``.

The data flow forward, in this order:

1. **Case-level preparation**: what several scenarios share, computed once per distinct
   input, before the stage that needs it.

   - the soil's transfer functions (step two's input; :func:`transfer_functions_key`,
     :func:`transfer_functions_for`, cached on disk);
   - the CLM foundation fitted to the soil when ``track.foundation = "calibrated"`` (step
     one's input; :func:`clm_key`, :func:`clm_fit_for`).

   :func:`prepare` computes both for one scenario (:class:`Prepared`); the engine
   (:mod:`pipeline.studies.engine`) computes each distinct one once, on the cluster.

2. **Step one** (:func:`step_one`): the absorbers tuned (``pipeline.modes.absorbers_for``),
   the vehicle over the defect on the flexible track, the forces into the soil
   (:class:`pipeline.h5io.SoilForces`); or the user's ``[soil] forces_file``.

3. **Step two** (:func:`step_two`): the ground velocity at the receivers (superposition of
   the transfer functions, or the direct 3D model) and its measures
   (:func:`pipeline.metrics.ground_measures`).

:func:`evaluate_scenario` is the whole chain. Given a folder, the steps also write the
scenario's ``vehicle_track.h5`` and ``soil.h5`` (``docs/results.md``).

The soil forces travel as one :class:`~pipeline.h5io.SoilForces` object from step one (or the
forces file) to step two: a per-point property of the loads (e.g. a footprint) is a field of
that object, read and written by :mod:`pipeline.h5io`, used by ``steps.soil.ground_velocity``;
the chain itself does not change.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.case import Resolved
from pipeline.h5io import SoilForces, read_soil_forces
from pipeline.metrics import ground_measures

__all__ = [
    "Prepared",
    "StepOne",
    "ScenarioResult",
    "transfer_functions_key",
    "transfer_functions_for",
    "clm_key",
    "clm_fit_for",
    "prepare",
    "step_one",
    "step_one_from_file",
    "step_two",
    "evaluate_scenario",
]

# Label of a progress line -> callback(done, total), or None (no progress lines).
ProgressFactory = Callable[[str], Callable[[int, int], None] | None]


# --- case-level preparation ------------------------------------------------------------------


def transfer_functions_key(resolved: Resolved) -> str | None:
    """Cache key of the scenario soil's transfer functions (``None``: the 3D route needs none)."""
    from soil_fem.transfer import tf_key

    soil = resolved.get("soil")
    return None if soil.model.kind == "3d" else tf_key(soil)


def transfer_functions_for(soil: Any, cache_dir: Path, *, progress=None, say=None):
    """The soil's transfer functions (``soil_fem.transfer.TransferFunctions``), from the cache
    or computed and cached."""
    from pipeline.steps.soil import transfer_functions

    return transfer_functions(soil, Path(cache_dir), progress=progress, say=say)[0]


def _uses_vehicle(resolved: Resolved) -> bool:
    return not resolved.extra("soil").forces_file


def clm_key(resolved: Resolved) -> str | None:
    """Key of the CLM fit step one needs (``None`` unless ``track.foundation = "calibrated"``
    and the scenario runs the vehicle): the soil and the footprint it is fitted to."""
    from pipeline import config

    if resolved.extra("track").foundation != "calibrated" or not _uses_vehicle(resolved):
        return None
    payload = {"soil": config.to_dict(resolved.get("soil")),
               "footprint": config.to_dict(resolved.get("clm"))}
    text = json.dumps(payload, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def clm_fit_for(resolved: Resolved, cache_dir: Path, *, progress=None, say=None):
    """The CLM foundation fitted to the scenario's soil (``soil_fem.clm_calibration.ClmFit``)."""
    from pipeline.clm import fit

    return fit(resolved, Path(cache_dir), progress=progress, say=say)


@dataclass(frozen=True)
class Prepared:
    """The case-level inputs of one scenario.

    Attributes
    ----------
    transfer_functions : soil_fem.transfer.TransferFunctions or None
        The soil's transfer functions (``None`` on the 3D route).
    clm_fit : soil_fem.clm_calibration.ClmFit or None
        The CLM foundation fitted to the soil (``None`` unless ``track.foundation =
        "calibrated"``).
    """

    transfer_functions: Any = None
    clm_fit: Any = None


def prepare(resolved: Resolved, cache_dir: Path, *, progress: ProgressFactory | None = None,
            say=None) -> Prepared:
    """The case-level inputs of one scenario, computed here (or read from the cache)."""
    prog = progress or (lambda label: None)
    tf = clm = None
    if transfer_functions_key(resolved) is not None:
        tf = transfer_functions_for(resolved.get("soil"), cache_dir,
                                    progress=prog("soil transfer functions"), say=say)
    if clm_key(resolved) is not None:
        clm = clm_fit_for(resolved, cache_dir, progress=prog("clm transfer functions"), say=say)
    return Prepared(tf, clm)


# --- step one --------------------------------------------------------------------------------


@dataclass(frozen=True)
class StepOne:
    """What step one hands to step two.

    Attributes
    ----------
    forces : SoilForces or None
        The forces the track puts into the soil (positive downward); ``None`` when they are
        in ``forces_file`` instead (:meth:`soil_forces` reads them).
    peak_contact_force_n : float
        Largest wheel/rail contact force over every time step [N] (NaN: forces from a file).
    absorbers : list of dict
        The step-one absorbers (host, body, x_m, model mass [kg], stiffness [N/m], damping
        [N s/m]; the one-rail model's values).
    dva_rows : list of dict
        The modal tunings used (``pipeline.modes.dva_table`` rows: physical device values).
    info : dict
        JSON-able details for ``provenance.json``.
    forces_file : str or None
        A file holding the forces (``vehicle_track.h5`` schema).
    """

    forces: SoilForces | None
    peak_contact_force_n: float
    absorbers: list[dict] = field(default_factory=list)
    dva_rows: list[dict] = field(default_factory=list)
    info: dict = field(default_factory=dict)
    forces_file: str | None = None

    def soil_forces(self) -> SoilForces:
        """The forces, from memory or read from ``forces_file``."""
        if self.forces is not None:
            return self.forces
        return read_soil_forces(Path(self.forces_file))

    def on_file(self, path: Path) -> StepOne:
        """The same result with its forces left in ``path`` (written by step one), so that
        holding it until step two costs no memory."""
        return dataclasses.replace(self, forces=None, forces_file=str(path))


class _Recording(dict):
    """A view of a tuning memo that remembers the entries a call used (its own rows)."""

    def __init__(self, memo: dict) -> None:
        super().__init__(memo)
        self.memo = memo
        self.used: list[Any] = []

    def __getitem__(self, key: Any) -> Any:
        self.used.append(key)
        return super().__getitem__(key)

    def __setitem__(self, key: Any, value: Any) -> None:
        super().__setitem__(key, value)
        self.memo[key] = value


def _with_fit(resolved: Resolved, clm_fit: Any) -> Resolved:
    from pipeline.clm import with_fit

    if resolved.extra("track").foundation != "calibrated":
        return resolved
    if clm_fit is None:
        raise ValueError("track.foundation = 'calibrated': step one needs the CLM fit to the "
                         "soil (pipeline.scenario.clm_fit_for)")
    return with_fit(resolved, clm_fit)


#: Key of the contact-patch tables (``vehicle_track.contact_patch.PatchTableCache``) in a
#: process's memo (tuning keys are tuples of another shape).
CONTACT_TABLES_KEY = ("contact_patch_tables",)
#: Key of the absorber tunings' systems and target modes in a process's memo
#: (``pipeline.modes.physical_absorber_table``: shared by scenarios that differ only in the
#: absorber's mass or location).
ABSORBER_TARGETS_KEY = ("absorber_targets",)


def forces_file_path(resolved: Resolved, case_folder: Path | None) -> Path | None:
    """The scenario's ``[soil] forces_file`` (relative to the case folder), or ``None``."""
    user = resolved.extra("soil").forces_file
    if not user:
        return None
    p = Path(user)
    return p if p.is_absolute() or case_folder is None else Path(case_folder) / p


def step_one(resolved: Resolved, *, clm_fit: Any = None, case_folder: Path | None = None,
             folder: Path | None = None, case_name: str = "", memo: dict | None = None,
             progress: ProgressFactory | None = None, say=None) -> StepOne:
    """Step one of a scenario: absorbers tuned, the vehicle over the defect, the soil forces.

    Parameters
    ----------
    resolved : Resolved
        One scenario of a ``tram_defect`` case.
    clm_fit : ClmFit, optional
        The CLM fit (:func:`clm_fit_for`); needed when ``track.foundation = "calibrated"``.
    case_folder : path, optional
        The case folder, which a relative ``[soil] forces_file`` is relative to.
    folder : path, optional
        Write ``vehicle_track.h5`` there (the scenario's output folder).
    case_name : str
        File attribute ``case``.
    memo : dict, optional
        Caches shared between the evaluations of one process: modal absorber tunings, their
        systems and target modes (under :data:`ABSORBER_TARGETS_KEY`) and the contact-patch
        tables (under :data:`CONTACT_TABLES_KEY`).
    progress : callable(label) -> callback or None, optional
        Progress lines (tuning, time integration).
    say : callable(str), optional
        Status lines.

    Returns
    -------
    StepOne
        With a forces file, the file's forces (nothing simulated, nothing written).
    """
    from pipeline.modes import absorbers_for
    from pipeline.steps.vehicle_track import soil_forces_of, write_vehicle_track_h5
    from vehicle_track.contact_patch import PatchTableCache
    from vehicle_track.simulate import simulate
    from vehicle_track.t2000 import build_t2000

    name = resolved.name
    user = forces_file_path(resolved, case_folder)
    if user is not None:
        if say is not None:
            say(f"vehicle_track[{name}]: skipped, [soil] forces_file supplies the forces")
        read_soil_forces(user)  # checked here, read again by step two
        return StepOne(None, math.nan, info={"forces_file": str(user)}, forces_file=str(user))
    prog = progress or (lambda label: None)
    sc = _with_fit(resolved, clm_fit)
    tunings = _Recording({} if memo is None else memo)
    targets = None if memo is None else memo.setdefault(ABSORBER_TARGETS_KEY, {})
    absorbers, absorber_info = absorbers_for(sc, cache=tunings, targets=targets, say=say,
                                             progress=prog(f"tune-dva[{name}]"))
    rough = sc.get("roughness")
    # the contact-patch tables depend on the wheel radius, defect and contact parameters only:
    # built once per process and shared by its scenarios
    tables = (PatchTableCache() if memo is None
              else memo.setdefault(CONTACT_TABLES_KEY, PatchTableCache()))
    res = simulate(build_t2000(sc.get("vehicle")), sc.get("track"), sc.get("defect"),
                   sc.get("simulation"), absorbers=absorbers, roughness=rough,
                   progress=prog(f"vehicle_track[{name}]"), contact_tables=tables)
    forces = soil_forces_of(res, sc.get("bearing"), sc.extra("track").rail_seat_spacing_m)
    if folder is not None:
        write_vehicle_track_h5(Path(folder) / "vehicle_track.h5", res, forces,
                               case=case_name, scenario=name)
    peak = float(np.max(res.peak_contact_force_n))
    info: dict[str, Any] = {
        "n_steps": res.n_steps, "dt_s": res.dt_s, "loop_wall_time_s": res.wall_time_s,
        "peak_contact_force_n": peak, "newton_failures": res.newton_failures,
        "absorbers": absorber_info,
    }
    if rough.enabled:
        info["roughness_seed"] = rough.seed
    if clm_fit is not None and sc is not resolved:
        info["clm_fit"] = {**clm_fit.track_overrides(), "rms_error": clm_fit.rms_error}
    rows = [r for key in dict.fromkeys(tunings.used) for r in tunings[key]]
    return StepOne(forces, peak, absorber_info, rows, info)


def step_one_from_file(resolved: Resolved, folder: Path, *,
                       case_folder: Path | None = None) -> StepOne:
    """Step one's result read back from the scenario's ``vehicle_track.h5`` in ``folder`` (or
    the forces file): for running step two alone on an earlier run's outputs."""
    user = forces_file_path(resolved, case_folder)
    path = user if user is not None else Path(folder) / "vehicle_track.h5"
    read_soil_forces(path)  # checked here, read again by step two
    return StepOne(None, math.nan, info={"forces_file": str(path)}, forces_file=str(path))


# --- step two --------------------------------------------------------------------------------


@dataclass(frozen=True)
class ScenarioResult:
    """Ground vibration of one scenario.

    Attributes
    ----------
    name : str
        Scenario name.
    time_s : ndarray [n_t]
        Sampling times of the ground velocity [s].
    velocity_m_per_s : ndarray [n_t, n_receivers]
        Vertical ground velocity, positive upward [m/s].
    receiver_xy_m : ndarray [n_receivers, 2]
        Receiver positions [m].
    measures : dict
        :func:`pipeline.metrics.ground_measures` of the velocity.
    peak_contact_force_n : float
        [N] (NaN when the forces came from a file).
    absorbers, dva_rows : list of dict
        As in :class:`StepOne`.
    info : dict
        ``{"vehicle_track": {...}, "soil": {...}}``: JSON-able details for provenance.
    """

    name: str
    time_s: np.ndarray
    velocity_m_per_s: np.ndarray
    receiver_xy_m: np.ndarray
    measures: Mapping[str, Any]
    peak_contact_force_n: float
    absorbers: list[dict] = field(default_factory=list)
    dva_rows: list[dict] = field(default_factory=list)
    info: dict = field(default_factory=dict)

    @property
    def receiver_distance_m(self) -> np.ndarray:
        """Distance of each receiver from the track axis, abs(y) [m]."""
        return np.abs(self.receiver_xy_m[:, 1])

    def outputs(self) -> dict[str, Any]:
        """The measures a study stores per point (arrays; ``absorbers`` as JSON text)."""
        m = self.measures
        return {
            "mtvv_m_per_s": m["mtvv_m_per_s"],
            "ppv_m_per_s": m["ppv_m_per_s"],
            "vdb": m["vdb"],
            "third_octave_db": m["third_octave_db"],
            "band_centres_hz": m["third_octave_centre_hz"],
            "receiver_distance_m": self.receiver_distance_m,
            "peak_contact_force_n": np.float64(self.peak_contact_force_n),
            "absorbers": np.str_(json.dumps(self.absorbers)),
        }


def step_two(resolved: Resolved, first: StepOne, transfer_functions: Any = None, *,
             folder: Path | None = None, case_name: str = "",
             progress: ProgressFactory | None = None, say=None) -> ScenarioResult:
    """Step two of a scenario: ground velocity at the receivers and its measures.

    Parameters
    ----------
    resolved : Resolved
        The scenario.
    first : StepOne
        Step one's result (:func:`step_one` or :func:`step_one_from_file`).
    transfer_functions : TransferFunctions, optional
        The soil's (:func:`transfer_functions_for`); not used on the 3D route
        (``soil.model.kind = "3d"``).
    folder : path, optional
        Write ``soil.h5`` there.
    case_name : str
        File attribute ``case``.
    progress, say : optional
        Progress (3D route) and status lines.

    Returns
    -------
    ScenarioResult
    """
    from pipeline.steps.soil import ground_velocity, ground_velocity_3d, write_soil_h5

    name = resolved.name
    soil = resolved.get("soil")
    rec = resolved.get("receivers").points_xy_m(resolved.get("defect").x_m)
    forces = first.soil_forces()
    if soil.model.kind == "3d":
        p3 = resolved.get("soil_3d")
        prog = progress or (lambda label: None)
        t, vel, info3 = ground_velocity_3d(soil, p3, forces, rec, progress=prog(f"soil 3d[{name}]"))
        key, fmax = "direct-3d", float(p3.fmax_hz)
        info = {"route": "3d", **{k: v for k, v in info3.items()
                                  if isinstance(v, int | float | str)}}
    else:
        tf = transfer_functions
        if tf is None:
            raise ValueError(f"scenario {name}: step two needs the soil's transfer functions "
                             "(pipeline.scenario.transfer_functions_for)")
        t, vel, left_out, refinement = ground_velocity(tf, forces, rec)
        key = transfer_functions_key(resolved)
        fmax = float(tf.info.get("fmax_resolved_hz", soil.model.fmax_hz))
        info = {"transfer_function_key": key,
                "left_out_force_share": [round(float(x), 6) for x in left_out],
                "footprints": bool(forces.has_footprints),
                "footprint_gauss_points": int(refinement.n_gauss),
                "footprint_relative_change": float(refinement.relative_change),
                "transfer_functions": {k: v for k, v in tf.info.items()
                                       if isinstance(v, int | float | str)}}
        if say is not None:
            say(f"soil[{name}]: {len(rec)} receivers, {forces.force_n.shape[1]} force points")
    if folder is not None:
        write_soil_h5(Path(folder) / "soil.h5", case=case_name, scenario=name, time_s=t,
                      velocity=vel, receivers_xy_m=rec, key=key, fmax_hz=fmax)
    return ScenarioResult(name, t, vel, rec, ground_measures(t, vel),
                          first.peak_contact_force_n, first.absorbers, first.dva_rows,
                          {"vehicle_track": first.info, "soil": info})


def evaluate_scenario(resolved: Resolved, prepared: Prepared, *,
                      case_folder: Path | None = None, folder: Path | None = None,
                      case_name: str = "", memo: dict | None = None,
                      progress: ProgressFactory | None = None, say=None) -> ScenarioResult:
    """The whole chain of one scenario: :func:`step_one`, then :func:`step_two`.

    Parameters
    ----------
    resolved : Resolved
        One scenario of a ``tram_defect`` case.
    prepared : Prepared
        Its case-level inputs (:func:`prepare`).
    case_folder, folder, case_name, memo, progress, say
        As for :func:`step_one` and :func:`step_two`.

    Returns
    -------
    ScenarioResult
    """
    first = step_one(resolved, clm_fit=prepared.clm_fit, case_folder=case_folder,
                     folder=folder, case_name=case_name, memo=memo, progress=progress, say=say)
    return step_two(resolved, first, prepared.transfer_functions, folder=folder,
                    case_name=case_name, progress=progress, say=say)

