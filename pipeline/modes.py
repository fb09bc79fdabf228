"""Modes, driving-point FRFs and absorber tuning of a tram case (``modes``, ``tune-dva``).

The linearized vehicle/track system (:mod:`vehicle_track.linearize`) is built per car group as
the paper does: the leading car group with the front bogie's motor wheel on the defect, the
central car group with the central bogie's front motor wheel on it. In each configuration the
coupled modes are named by shape (:mod:`vehicle_track.mode_naming`) and the group's named modes
(car bounce, bogie bounce, bogie pitch, axle hop: the group's vehicle on the equivalent track,
:mod:`vehicle_track.named_modes`) are matched to them. Absorbers are tuned on each group's named
bogie bounce (:mod:`vehicle_track.absorber_tables`).

Absorber masses in a case are physical device masses: one device per bogie, one on the rail at
the defect (one per rail, both rails equipped), one on the sleeper under the defect. Step one
models one rail (a symmetric half vehicle on a half track), so a bogie or sleeper device
enters that model with half its mass (``t2000.HALF_MODEL_SHARE``) and a rail device whole.
Tuning runs on the same half model with the model's share, so stiffness and damping scale with
the mass and the mass ratios are the physical ones; :func:`physical_absorber_table` reports the
physical device values (and the physical effective masses).
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from pipeline import schema
from pipeline.case import Case, Resolved
from pipeline.h5io import put, read_strings

FRF_BAND_HZ = (0.5, 200.0)
N_FRF = 400


def _configuration(sc: Resolved) -> dict[str, Any]:
    """Where the car groups' driving wheels stand: the ``**configuration`` keywords of
    ``mode_tables`` / ``half_model_absorber_table`` / ``system_builder``."""
    sim = sc.get("simulation")
    return {"contact_params": sim.contact, "x_defect_m": sc.get("defect").x_m,
            "sleeper_offset_m": sim.sleeper_offset_m}


def _groups(sc: Resolved):
    from vehicle_track.t2000 import car_groups

    return car_groups(sc.get("vehicle"))


def mode_tables(sc: Resolved):
    """Coupled and named modes of the linearized T2000 (``vehicle_track.mode_tables.ModeTables``
    for the ``modes/`` and ``named_modes/`` groups of ``modes.h5``)."""
    from vehicle_track import mode_tables as mt
    from vehicle_track.t2000 import build_t2000

    return mt.mode_tables(build_t2000(sc.get("vehicle")), sc.get("track"), _groups(sc),
                          params=sc.get("modes"), **_configuration(sc))


def physical_absorber_table(sc: Resolved, *, bogie_kg: tuple[float, ...],
                            rail_kg: tuple[float, ...], sleeper_kg: tuple[float, ...],
                            progress=None, targets: dict | None = None) -> list[dict]:
    """Tuned absorbers (physical device values) per car group, location and mass.

    The half model is tuned with each device's share (``HALF_MODEL_SHARE``); mass, stiffness,
    damping and effective mass are scaled back to the whole device and the whole vehicle
    (``model_*`` keys keep the half model's), the mass ratio is unchanged. ``targets`` (a dict
    the caller keeps) shares the coupled systems and target modes between calls: they do not
    depend on the masses, so scenarios that differ only in the absorber's mass or location
    build and name them once.
    """
    from vehicle_track.absorber_tables import half_model_absorber_table
    from vehicle_track.t2000 import HALF_MODEL_SHARE, build_t2000

    share = HALF_MODEL_SHARE
    want = {("bogie", share["bogie"] * m): m for m in bogie_kg}
    want |= {("rail", share["rail"] * m): m for m in rail_kg}
    want |= {("sleeper", share["sleeper"] * m): m for m in sleeper_kg}
    params = replace(
        sc.get("modes"),
        vehicle_dva_masses_kg=tuple(share["bogie"] * m for m in bogie_kg),
        track_dva_masses_kg=tuple(sorted({mm for (loc, mm) in want if loc != "bogie"})))
    locations = [loc for loc, kg in (("bogie", bogie_kg), ("rail", rail_kg),
                                     ("sleeper", sleeper_kg)) if kg]
    if targets is not None:
        # the systems and target modes depend on everything but the masses
        targets = targets.setdefault(
            _tuning_key(sc, replace(params, vehicle_dva_masses_kg=(), track_dva_masses_kg=())),
            {})
    rows, _ = half_model_absorber_table(build_t2000(sc.get("vehicle")), sc.get("track"),
                                        _groups(sc), params=params, progress=progress,
                                        locations=locations, targets=targets,
                                        **_configuration(sc))
    out = []
    for row in rows:
        if (row["location"], row["mass_kg"]) not in want:
            continue  # a model mass that only another location asked for
        s = share[row["location"]]
        out.append({**row, "model_mass_kg": row["mass_kg"],
                    "model_stiffness_n_per_m": row["stiffness_n_per_m"],
                    "model_damping_n_s_per_m": row["damping_n_s_per_m"],
                    "model_effective_mass_kg": row["effective_mass_kg"],
                    "mass_kg": row["mass_kg"] / s,
                    "stiffness_n_per_m": row["stiffness_n_per_m"] / s,
                    "damping_n_s_per_m": row["damping_n_s_per_m"] / s,
                    "effective_mass_kg": row["effective_mass_kg"] / s})
    return out


def _tuning_key(sc: Resolved, modes) -> tuple[str, ...]:
    """What a scenario's absorber tuning depends on besides the device (vehicle, track,
    simulation, defect and the ``[modes]`` settings ``modes``), as a hashable key."""
    return (repr(sc.get("vehicle")), repr(sc.get("track")), repr(sc.get("simulation")),
            repr(sc.get("defect")), repr(modes))


#: What the progress line says the absorbers are tuned on, per ``modes.absorber_target``.
_TARGET_SAY = {"named": "named bogie bounce of each car group",
               "coupled_match": "coupled model's match of each car group's bogie bounce"}


def absorbers_for(sc: Resolved, *, cache: dict | None = None, targets: dict | None = None,
                  say=None, progress=None) -> tuple[tuple, list[dict]]:
    """Step one's absorbers for a scenario's ``dva`` (none, explicit or modal tuning).

    The physical device (``DvaSpec.absorber`` for explicit values, else the tuned physical
    table of its car group) enters the one-rail model with its ``HALF_MODEL_SHARE``.
    ``cache`` (a dict the caller keeps) shares tunings between scenarios of a run, ``targets``
    (another) the systems and target modes they are tuned on (:func:`physical_absorber_table`).

    Returns
    -------
    absorbers : tuple of vehicle_track.absorber.Absorber
        Model values, placed (bogie: one per car group's bogie; rail/sleeper: at the defect).
    info : list of dict
        ``host``, ``body``, ``x_m``, ``model_mass_kg``, ``model_stiffness_n_per_m``,
        ``model_damping_n_s_per_m`` per absorber (run provenance).
    """
    from vehicle_track.absorber import Absorber
    from vehicle_track.t2000 import HALF_MODEL_SHARE, TRACK_ABSORBER_CAR

    spec = sc.dva
    if spec is None:
        return (), []
    if spec.tuning == "explicit":
        device = {"leading": spec.absorber(), "central": spec.absorber()}
    else:
        kw = {"bogie_kg": (), "rail_kg": (), "sleeper_kg": ()}
        kw[f"{spec.location}_kg"] = (spec.mass_kg,)
        cache = {} if cache is None else cache
        key = (*_tuning_key(sc, sc.get("modes")), spec.location, spec.mass_kg)
        if key not in cache:
            if say is not None:
                say(f"tuning a {spec.mass_kg:g} kg absorber on the {spec.location} "
                    f"({_TARGET_SAY[sc.get('modes').absorber_target]})")
            cache[key] = physical_absorber_table(sc, progress=progress, targets=targets, **kw)
        device = {r["car"]: Absorber(spec.mass_kg, r["stiffness_n_per_m"],
                                     r["damping_n_s_per_m"], host=spec.location)
                  for r in cache[key]}
    share = HALF_MODEL_SHARE[spec.location]
    if spec.location == "bogie":
        absorbers = tuple(device[g.car].scaled(share).placed("bogie", body=g.bogie,
                                                             name=f"dva_{g.bogie}")
                          for g in _groups(sc))
    else:
        x_host = sc.get("defect").x_m
        if spec.location == "sleeper":
            # the defect sits in mid-span: name the sleeper just after it explicitly
            x_host += sc.get("simulation").sleeper_offset_m
        absorbers = (device[TRACK_ABSORBER_CAR].scaled(share).placed(
            spec.location, x_m=x_host, name=f"dva_{spec.location}"),)
    info = [{"host": a.host, "body": a.body, "x_m": a.x_m, "model_mass_kg": a.mass_kg,
             "model_stiffness_n_per_m": a.stiffness_n_per_m,
             "model_damping_n_s_per_m": a.damping_n_s_per_m} for a in absorbers]
    return absorbers, info


# --- FRFs ----------------------------------------------------------------------------------


def driving_point_frfs(sc: Resolved, rows: list[dict]) -> dict[str, dict[str, np.ndarray]]:
    """Driving-point receptance per car group, without and with each tuned absorber.

    Returns ``{car: {"frequency_hz": f, "no DVA": H, "<location> <mass> kg": H, ...}}``.
    """
    from vehicle_track.absorber import Absorber
    from vehicle_track.absorber_tables import driving_point_frf
    from vehicle_track.mode_tables import system_builder
    from vehicle_track.t2000 import build_t2000

    build = system_builder(build_t2000(sc.get("vehicle")), sc.get("track"), **_configuration(sc))
    kind = sc.get("modes").driving_point
    f = np.geomspace(*FRF_BAND_HZ, N_FRF)
    out: dict[str, dict[str, np.ndarray]] = {}
    for g in _groups(sc):
        if not g.reference:
            continue
        system = build(g)
        curves = {"frequency_hz": f, "no DVA": driving_point_frf(system, g, f, kind=kind)}
        for r in rows:
            if r["car"] != g.car:
                continue
            absorber = Absorber(r["model_mass_kg"], r["model_stiffness_n_per_m"],
                                r["model_damping_n_s_per_m"], host=r["location"])
            curves[f"{r['location']} {r['mass_kg']:g} kg"] = driving_point_frf(
                system, g, f, absorber, kind=kind)
        out[g.car] = curves
    return out


# --- modes.h5 ------------------------------------------------------------------------------

#: ``dva/``, ``modes/`` and ``named_modes/`` datasets of modes.h5: (name, units[, description]),
#: from the results contract (pipeline/schema.py).
DVA_COLUMNS = tuple((n, u) for n, u, _ in schema.columns("modes.h5", "dva"))
MODE_COLUMNS = schema.columns("modes.h5", "modes")
NAMED_COLUMNS = schema.columns("modes.h5", "named_modes")


def _named_rows(tables) -> list[dict]:
    from vehicle_track.mode_tables import named_mode_rows
    from vehicle_track.t2000 import HALF_MODEL_SHARE, PAPER_TABLE2

    out = []
    for r in named_mode_rows(tables.named):
        pf, pz = PAPER_TABLE2.get((r["car"], r["label"]), (np.nan, np.nan))
        out.append({**r, "effective_mass_kg": r["effective_mass_kg"] / HALF_MODEL_SHARE["bogie"],
                    "paper_frequency_hz": pf, "paper_damping_ratio": pz})
    return out


def write_modes_h5(path: Path, tables, dva: list[dict] | None,
                   frfs: dict[str, dict[str, np.ndarray]] | None) -> None:
    """``modes/``, ``named_modes/``, ``dva/`` and ``frf/<car>/`` groups (``docs/results.md``).

    ``tables`` is a :class:`vehicle_track.mode_tables.ModeTables`.
    """
    with h5py.File(path, "w") as f:
        for col, unit, desc in MODE_COLUMNS:
            put(f, f"modes/{col}", [r[col] for r in tables.coupled], unit, description=desc)
        named = _named_rows(tables)
        for col, unit, desc in NAMED_COLUMNS:
            put(f, f"named_modes/{col}", [r[col] for r in named], unit, description=desc)
        if dva:
            for col, unit in DVA_COLUMNS:
                put(f, f"dva/{col}", [r[col] for r in dva], unit)
        for car, curves in (frfs or {}).items():
            g = f.create_group(f"frf/{car}")
            put(g, "frequency_hz", curves["frequency_hz"], "Hz")
            names = [k for k in curves if k != "frequency_hz"]
            put(g, "curve", names, "")
            put(g, "receptance_magnitude_m_per_n",
                np.stack([np.abs(curves[k]) for k in names], axis=1), "m/N",
                description="driving-point receptance |x/F| at the motor wheel on the defect")


def _column(f, name):
    ds = f[name]
    return read_strings(ds) if ds.dtype.kind == "O" else ds[()]


def report_tables(path: Path) -> list[tuple[str, list[str], list[str], list[list]]]:
    """Named-mode (beside the paper's Table 2), coupled-mode and absorber tables from
    ``modes.h5`` for the report: a list of ``(title, header, units, rows)``."""
    out = []
    with h5py.File(path, "r") as f:
        if "named_modes" in f:
            d = {c: _column(f, f"named_modes/{c}") for c, _, _ in NAMED_COLUMNS}
            rows = [[d["car"][i], d["label"][i], d["frequency_hz"][i],
                     d["paper_frequency_hz"][i],
                     d["frequency_hz"][i] / d["paper_frequency_hz"][i] - 1.0,
                     d["damping_ratio"][i], d["paper_damping_ratio"][i],
                     d["effective_mass_kg"][i], d["mac"][i]] for i in range(len(d["car"]))]
            out.append(("Named modes (track flexibility included) and the paper's Table 2",
                        ["car", "mode", "frequency", "paper frequency", "relative difference",
                         "damping ratio", "paper damping ratio", "effective mass at bogie",
                         "MAC with coupled mode"],
                        ["", "", "Hz", "Hz", "1", "1", "1", "kg", "1"], rows))
        d = {c: _column(f, f"modes/{c}") for c in ("configuration", "label", "car",
                                                    "frequency_hz", "damping_ratio")}
        rows = [[d["configuration"][i], d["car"][i], d["label"][i], d["frequency_hz"][i],
                 d["damping_ratio"][i]] for i in range(len(d["label"]))
                if d["label"][i] != "track"]
        out.append(("Vehicle modes of the coupled vehicle/track model",
                    ["configuration", "car", "mode", "frequency", "damping ratio"],
                    ["", "", "", "Hz", "1"], rows))
        if "dva" in f:
            # files written before a column existed show the columns they have
            have = [(c, u) for c, u in DVA_COLUMNS if c in f["dva"]]
            cols = [c for c, _ in have]
            data = {c: _column(f, f"dva/{c}") for c in cols}
            n = len(data["car"])
            out.append(("Tuned absorbers", cols, [u for _, u in have],
                        [[data[c][i] for c in cols] for i in range(n)]))
    return out


def frf_figures(path: Path, fig_dir: Path) -> list[tuple[Path, str]]:
    """Driving-point FRF figures (paper Fig. 7-8) from ``modes.h5``."""
    from pipeline import figures

    figs = []
    with h5py.File(path, "r") as f:
        if "frf" not in f:
            return figs
        for car in f["frf"]:
            g = f[f"frf/{car}"]
            names = read_strings(g["curve"])
            mag = g["receptance_magnitude_m_per_n"][()]
            fr = g["frequency_hz"][()]
            for group, sel in (("vehicle", ("no DVA", "bogie")),
                               ("track", ("no DVA", "rail", "sleeper"))):
                curves = {n: mag[:, i] for i, n in enumerate(names) if n.startswith(sel)}
                if len(curves) < 2:
                    continue
                p = figures.frf_magnitudes(
                    fig_dir / f"frf_{car}_{group}.png", fr, curves,
                    ylabel="Receptance |x/F| [m/N]",
                    title=f"Driving-point FRF at the motor wheel, {car} car, DVA on the {group}")
                figs.append((p, f"Driving-point receptance with and without DVA on the {group}"
                                f", {car} car (paper Fig. {7 if group == 'vehicle' else 8})"))
    return figs


# --- CLI -----------------------------------------------------------------------------------


def _print_rows(rows: list[dict], cols: list[tuple[str, str]]) -> None:
    head = "  ".join(f"{c}{' [' + u + ']' if u else '':<0}" for c, u in cols)
    print(head)
    for r in rows:
        cells = []
        for c, _ in cols:
            v = r[c]
            cells.append(f"{v:.5g}" if isinstance(v, float) else str(v))
        print("  ".join(cells))


def _write(args, case: Case, modes, dva, frfs) -> Path:
    from pipeline.outputs import staged_output

    target = Path(args.out) if args.out else case.folder / "outputs"
    with staged_output(target, keep_existing=True) as tmp:
        write_modes_h5(tmp / "modes.h5", modes, dva, frfs)
        if frfs:
            (tmp / "figures").mkdir(exist_ok=True)
            for fig, _ in frf_figures(tmp / "modes.h5", tmp / "figures"):
                print(f"figure {target / 'figures' / fig.name}", file=sys.stderr)
    return target / "modes.h5"


def cmd_modes(args, case: Case) -> int:
    sc = case.base
    tables = mode_tables(sc)
    print(f"named modes of the linearized vehicle/track ({case.name}, scenario {sc.name}; "
          "paper: Kouroussis et al. 2019 Table 2)")
    _print_rows(_named_rows(tables), [("car", ""), ("label", ""), ("frequency_hz", "Hz"),
                                      ("paper_frequency_hz", "Hz"), ("damping_ratio", "1"),
                                      ("paper_damping_ratio", "1"), ("effective_mass_kg", "kg"),
                                      ("mac", "1")])
    path = _write(args, case, tables, None, None)
    print(f"written {path}", file=sys.stderr)
    return 0


def cmd_tune_dva(args, case: Case) -> int:
    sc = case.base
    p = sc.get("modes")
    from pipeline.progress import Progress

    prog = None if args.quiet else Progress("tune-dva")
    dva = physical_absorber_table(sc, bogie_kg=p.vehicle_dva_masses_kg,
                                  rail_kg=p.track_dva_masses_kg,
                                  sleeper_kg=p.track_dva_masses_kg, progress=prog)
    print(f"tuned absorbers ({case.name}; physical device values, see docs/theory/modes_dva.md)")
    _print_rows(dva, list(DVA_COLUMNS[:8]))
    frfs = driving_point_frfs(sc, dva)
    path = _write(args, case, mode_tables(sc), dva, frfs)
    print(f"written {path}", file=sys.stderr)
    return 0


def write_run_modes(path: Path, sc: Resolved, rows: list[dict],
                    tables=None) -> dict[str, Any]:
    """Write ``modes.h5`` in a run: the mode tables (``tables``, or computed here), the
    absorbers tuned for its scenarios and their FRFs (so the report carries the paper's
    Tables 2-4 and Fig. 7-8)."""
    tables = mode_tables(sc) if tables is None else tables
    write_modes_h5(path, tables, rows, driving_point_frfs(sc, rows))
    return {"n_modes": len(tables.coupled), "n_named_modes": len(tables.named),
            "n_tuned_absorbers": len(rows)}
