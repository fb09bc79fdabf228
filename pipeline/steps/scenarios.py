"""Steps ``vehicle_track`` and ``soil`` of a tram case: every scenario's chain, in parallel.

Each scenario is the scenario chain of :mod:`pipeline.scenario` (step one, then step two; or one
of them with ``--steps``), evaluated on the local cores by the study engine
(:class:`pipeline.studies.engine.Engine`, ``--workers N``) and writing
``scenarios/<name>/vehicle_track.h5`` and ``soil.h5``. The case-level inputs (the soil's
transfer functions, CLM fits) are computed once each, on a worker, while other workers already
run step one of the scenarios that do not wait on them. When scenarios have tuned absorbers,
``modes.h5`` gets the modes, the tunings and their FRFs for the report.

The numbers do not depend on the number of workers: each scenario is computed by the same
functions from the same inputs, whichever worker runs it.
"""

from __future__ import annotations

import time
from typing import Any

from pipeline.progress import format_seconds
from pipeline.run import RunContext
from pipeline.studies.engine import Engine, ScenarioChain, Task, available_cores
from pipeline.studies.store import PointResult

CHAIN_STEPS = ("vehicle_track", "soil")


def run(ctx: RunContext) -> dict[str, dict[str, Any]]:
    """Run the planned steps (``ctx.stages``) of every scenario; ``{step: provenance}``."""
    stages = tuple(s for s in CHAIN_STEPS if s in (ctx.stages or CHAIN_STEPS))
    case = ctx.case
    evaluator = ScenarioChain(stages=stages)
    tasks = [Task(name, sc, label=name,
                  options={"folder": str(ctx.out / "scenarios" / name),
                           "case_folder": str(case.folder), "case_name": case.name})
             for name, sc in case.scenarios.items()]
    n_shared = len({s.key for t in tasks for s in evaluator.shared(t.resolved, ctx.cache_dir)})
    n_workers = min(ctx.workers or available_cores(), len(tasks) + n_shared)
    t0 = time.perf_counter()
    done: list[str] = []
    started: dict[str, dict] = {}
    modes: list[Any] = []  # the future writing modes.h5, once every step one is done

    def arrived(res: PointResult) -> None:
        if not res.ok:
            if res.exception is not None:
                res.exception.add_note(f"(scenario {res.key}, on a worker)")
                raise res.exception
            raise RuntimeError(f"scenario {res.key}: {res.error}")
        done.append(res.key)
        e = res.info.get("engine", {})
        ctx.say(f"[{res.key}] done ({len(done)}/{len(tasks)} scenarios, "
                f"{format_seconds(time.perf_counter() - t0)} elapsed): step one "
                f"{format_seconds(e.get('start_s', 0.0))}, step two "
                f"{format_seconds(e.get('finish_s', 0.0))}")

    with Engine(evaluator, cache_dir=ctx.cache_dir, n_workers=n_workers) as eng:
        # the mode tables depend on the base scenario only: computed from the start, on a
        # worker the transfer functions do not hold, instead of after every step one
        tables = (eng.submit(base_mode_tables, case.base)
                  if "vehicle_track" in stages and _tunes_absorbers(case)
                  and case.base.extra("track").foundation != "calibrated" else None)

        def step_one_done(key: str, summary: dict) -> None:
            # modes.h5 needs every scenario's tunings; it is written on the cluster while the
            # remaining step twos (and the transfer functions they wait for) still run
            started[key] = summary
            if len(started) == len(tasks):
                rows = [r for t in tasks for r in started[t.key]["dva_rows"]]
                if rows:
                    modes.append(_submit_modes(eng, evaluator, ctx, rows, tables))

        ctx.say(f"scenarios: {len(tasks)} on {eng.n_workers} local worker(s); "
                f"{n_shared} shared input(s) (transfer functions, CLM fits) computed once")
        results = eng.run(tasks, on_result=arrived, verbose=not ctx.quiet,
                          on_started=step_one_done if "vehicle_track" in stages else None)
        modes_info = modes[0].result() if modes else None
        shared_info = dict(eng.shared_info)
    return _provenance(ctx, stages, results, modes_info, shared_info, n_workers)


def _provenance(ctx: RunContext, stages: tuple[str, ...], results: dict[str, PointResult],
                modes_info: dict | None, shared_info: dict[str, Any],
                n_workers: int) -> dict[str, dict[str, Any]]:
    vt: dict[str, Any] = {"scenarios": {}, "workers": n_workers}
    soil: dict[str, Any] = {"scenarios": {}, "workers": n_workers}
    for name in ctx.case.scenarios:
        info = results[name].info
        timing = info.get("engine", {})
        if "vehicle_track" in stages:
            vt["scenarios"][name] = {**info.get("vehicle_track", {}),
                                     "wall_time_s": timing.get("start_s"),
                                     "worker": timing.get("start_worker")}
        if "soil" in stages:
            entry = dict(info.get("soil", {}))
            tf_info = entry.pop("transfer_functions", None)
            if tf_info is not None:
                soil.setdefault("transfer_functions", {})[entry["transfer_function_key"]] = \
                    tf_info
            soil["scenarios"][name] = {**entry, "wall_time_s": timing.get("finish_s"),
                                       "worker": timing.get("finish_worker")}
    soil["shared_inputs"] = shared_info
    if modes_info is not None:
        vt["modes"] = modes_info
    seeds = {f"{n}.roughness": i["roughness_seed"] for n, i in vt["scenarios"].items()
             if "roughness_seed" in i}
    ctx.info.setdefault("seeds", {}).update(seeds)
    out = {"vehicle_track": vt, "soil": soil}
    return {k: v for k, v in out.items() if k in stages}


def _tunes_absorbers(case: Any) -> bool:
    """Whether a scenario of ``case`` tunes an absorber on the modes (so modes.h5 is due)."""
    return any(sc.dva is not None and sc.dva.tuning != "explicit"
               for sc in case.scenarios.values())


def base_mode_tables(base: Any) -> Any:
    """The base scenario's mode tables (``vehicle_track.mode_tables.ModeTables``), on a
    worker."""
    from pipeline.modes import mode_tables

    return mode_tables(base)


def _submit_modes(eng: Engine, evaluator: ScenarioChain, ctx: RunContext,
                  rows: list[dict], tables: Any = None) -> Any:
    """Write ``modes.h5`` on the cluster (a future of its provenance); ``tables``: the future
    of :func:`base_mode_tables`, or None to compute them there."""
    base = ctx.case.base
    fit = next((eng.shared_future(s.key) for s in evaluator.shared(base, ctx.cache_dir)
                if s.name == "clm_fit"), None)
    return eng.submit(write_modes, str(ctx.out / "modes.h5"), base, rows, fit,
                      str(ctx.cache_dir), tables)


def write_modes(path: str, base: Any, rows: list[dict], fit: Any = None,
                cache_dir: str | None = None, tables: Any = None) -> dict[str, Any]:
    """``modes.h5`` of a run: the base scenario's modes (its foundation calibrated with
    ``fit``, or fitted here, when the case asks for it; ``tables`` when computed already),
    the tunings the scenarios used (each once, in scenario order) and their FRFs."""
    from pathlib import Path

    from pipeline import scenario as chain
    from pipeline.clm import with_fit
    from pipeline.modes import write_run_modes

    if base.extra("track").foundation == "calibrated":
        base = with_fit(base, fit if fit is not None else chain.clm_fit_for(base, cache_dir))
    unique = list({repr(sorted(r.items())): r for r in rows}.values())
    return write_run_modes(Path(path), base, unique, tables)
