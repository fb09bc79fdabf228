"""Benchmark of a parameter sweep on the Dask engine: 24 points of the T2000 case.

Usage::

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/sweep.py              # T2000, full
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/sweep.py --coarse     # T2000, coarse profile
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/sweep.py --coarse --points 4  # first 4 only
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/sweep.py --synthetic  # engine overhead only
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/sweep.py --synthetic --work-s 1  # 1 s points
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/sweep.py --optimizer-check  # H2 absorber
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/sweep.py --modal-check  # explicit = modal?

The sweep is 4 speeds (18-40 km/h) x 2 absorber masses x 3 locations (bogie, rail, sleeper)
= 24 points, one soil (so one set of transfer functions). It prints:

- a standalone run of the first point in this process (transfer functions, then one
  evaluation), the reference for the time of one point;
- the sweep on a LocalCluster of 1 worker and of 2 workers (fresh point stores, shared
  transfer-function cache): wall time, time per point (wall / 24), mean evaluation time on a
  worker, and the speed-up of 2 workers over 1.

``--synthetic`` runs the same machinery on the ``lamb`` case with the synthetic evaluation
(4 amplitudes x 2 pulse frequencies x 3 half-space Poisson ratios = 24 points, 3 soils): it
measures the engine's own overhead (the synthetic evaluation lives with the tests:
``tests/pipeline/railvib_synthetic.py``).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
# the project before this folder (which holds a vehicle_track.py of its own), then the
# synthetic evaluation (tests/pipeline), importable by name here and on the workers
sys.path[:0] = [str(ROOT), str(ROOT / "tests" / "pipeline")]


def t2000_table(speed_key: str) -> dict:
    return {
        "mode": "grid",
        # up to 40 km/h: at 50 km/h (13.9 m/s) the coarse profile's 0.1 ms step takes fewer
        # than 4 steps over the 5 mm joint, which validation refuses (pipeline/limits.py)
        speed_key: [5.0, 6.94, 8.33, 11.1],
        "scenario.dva.mass_kg": [100.0, 200.0],
        "scenario.dva.location": ["bogie", "rail", "sleeper"],
    }


def synthetic_table() -> dict:
    return {
        "mode": "grid",
        "source.amplitude_n": [250.0, 500.0, 1000.0, 2000.0],
        "source.pulse_hz": [5.0, 10.0],
        "soil.halfspace.poisson_ratio": [0.25, 0.3, 0.35],
    }


def optimizer_check() -> int:
    """The two H2-absorber cases of tests/pipeline/test_optimize.py, with their figures."""
    import importlib.util
    import math

    from pipeline import case as case_mod
    from pipeline.studies import optimize
    from pipeline.studies.engine import Engine

    spec = importlib.util.spec_from_file_location(
        "h2_fake", ROOT / "tests" / "pipeline" / "test_optimize.py")
    t = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(t)
    case_mod.KINDS["tram_defect"] = {"source": t.LambSourceParams,
                                     "receivers": t.ReceiversParams}
    k_dh, c_dh = t.M_A * (t.F_DH * t.W_P) ** 2, 2 * t.M_A * t.XI_DH * t.W_P
    k_h2, c_h2 = t.M_A * (t.F_H2 * t.W_P) ** 2, 2 * t.M_A * t.Z_H2 * t.F_H2 * t.W_P
    gain = 10 * math.log10(t.variance(k_dh, c_dh) / t.variance(k_h2, c_h2))
    print(f"H2 optimum (closed form): f = {t.F_H2:.5f}, zeta = {t.Z_H2:.5f}; gain over "
          f"Den Hartog {gain:.4f} dB")
    for table in ('scenario = "rail"\nmax_evaluations = 150\ntolerance = 0.002',
                  'scenario = "rail"\nmethod = "differential_evolution"\n'
                  'max_evaluations = 96\npopulation = 8\nseed = 3\n'
                  'stiffness_factors = [0.8, 1.25]\ndamping_factors = [0.5, 2.0]'):
        with tempfile.TemporaryDirectory() as tmp:
            d = Path(tmp)
            with Engine(t.FAKE, cache_dir=d, n_workers=2, processes=False) as eng:
                s = optimize.run_optimize(t.write_case(d, table), out=d / "out", cache_dir=d,
                                          evaluator=t.FAKE, engine=eng, quiet=True)
        f, z = t.h2_point(s)
        g = s.designs["frf_tuned"].objective_db - s.designs["ground_optimized"].objective_db
        print(f"{s.search.message}: f/f_H2 - 1 = {f / t.F_H2 - 1:.2e}, zeta/zeta_H2 - 1 = "
              f"{z / t.Z_H2 - 1:.2e}, gain {g:.4f} dB, {s.search.n_batches} batches, "
              f"{s.n_full_evaluations} full evaluations")
    return 0


def modal_check(scenario: str, mass_kg: float, cache: Path | None) -> int:
    """The explicit design with the modal tuning's (k, c) against the modal design (coarse)."""
    from pipeline import scenario as chain
    from pipeline.case import load_case
    from pipeline.run import default_cache_dir
    from pipeline.studies import optimize, points

    case = load_case(ROOT / "cases" / "t2000", coarse=True)
    cache = cache or default_cache_dir()
    res = points.PointResolver(case)
    modal = res.resolve(scenario, {})
    prepared = chain.prepare(modal, cache)
    out_modal = chain.evaluate_scenario(modal, prepared).outputs()
    k, c, uniform = optimize.modal_start(out_modal, mass_kg)
    expl = res.resolve(scenario, {"scenario.dva.tuning": "explicit",
                                  "scenario.dva.stiffness_n_per_m": k,
                                  "scenario.dva.damping_n_s_per_m": c})
    out_expl = chain.evaluate_scenario(expl, prepared).outputs()
    a = np.asarray(out_modal["mtvv_m_per_s"])
    b = np.asarray(out_expl["mtvv_m_per_s"])
    diff = float(np.max(np.abs(a / b - 1)))
    print(f"{scenario}: modal k = {k:.6g} N/m, c = {c:.6g} N s/m (uniform: {uniform}); "
          f"MTVV modal vs explicit: max relative difference {diff:.2e}")
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--synthetic", action="store_true",
                    help="lamb case + synthetic evaluation (engine overhead)")
    ap.add_argument("--work-s", type=float, default=0.0,
                    help="with --synthetic: CPU-bound work per point [s]")
    ap.add_argument("--coarse", action="store_true", help="the case's coarse profile")
    ap.add_argument("--speed-key", default="simulation.speed_m_per_s",
                    help="case key of the train speed [m/s]")
    ap.add_argument("--cache", type=Path, default=None,
                    help="transfer-function cache (default: the pipeline's)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--points", type=int, default=None,
                    help="only the first N points of the grid (a quicker measure)")
    ap.add_argument("--optimizer-check", action="store_true",
                    help="the optimizer on the H2 absorber problem of the tests, figures")
    ap.add_argument("--modal-check", action="store_true",
                    help="T2000 coarse: explicit design with the modal (k, c) = modal design?")
    args = ap.parse_args()

    if args.optimizer_check:
        return optimizer_check()
    if args.modal_check:
        return modal_check("dva_rail_200kg", 200.0, args.cache)
    from pipeline.case import load_case
    from pipeline.run import default_cache_dir
    from pipeline.studies import engine, points, sweep

    if args.synthetic:
        from railvib_synthetic import synthetic_evaluator

        case = load_case(ROOT / "cases" / "lamb", coarse=args.coarse)
        evaluator = synthetic_evaluator(args.work_s)
        table = synthetic_table()
    else:
        case = load_case(ROOT / "cases" / "t2000", coarse=args.coarse)
        evaluator = engine.ScenarioChain()
        table = t2000_table(args.speed_key)
    case = dataclasses.replace(case, raw={**case.raw, "sweep": table},
                               scenarios={case.base.name: case.base})
    cache = args.cache or (Path(tempfile.mkdtemp(prefix="railvib-bench-cache-"))
                           if args.synthetic else default_cache_dir())
    if args.points:
        # the first N grid points, as a zip sweep over their values
        full = points.expand(points.parse_sweep(case))[: args.points]
        table = {"mode": "zip", **{k: [p.values[k] for p in full] for k in full[0].values}}
        case = dataclasses.replace(case, raw={**case.raw, "sweep": table})
    spec = points.parse_sweep(case)
    pts = points.expand(spec)
    print(f"case {case.name}{' (coarse)' if args.coarse else ''}, evaluator "
          f"{evaluator.name}: {len(pts)} points, {spec.mode} over {', '.join(spec.keys)}")

    # standalone: the first point in this process (its shared inputs first, to warm the cache)
    r0 = points.PointResolver(case).resolve(pts[0].scenario, pts[0].values)
    task = engine.Task("p0", r0, options={"case_folder": str(case.folder)})
    t0 = time.perf_counter()
    engine.evaluate_here(evaluator, task, cache)
    t_first = time.perf_counter() - t0
    t0 = time.perf_counter()
    one = engine.evaluate_here(evaluator, task, cache)
    t_one = time.perf_counter() - t0
    print(f"standalone: first evaluation (shared inputs computed or read from {cache}) "
          f"{t_first:.3f} s, again {t_one:.3f} s (of which on the stages "
          f"{one.wall_time_s:.3f} s)")

    rows = []
    for n in args.workers:
        with tempfile.TemporaryDirectory(prefix="railvib-bench-") as tmp:
            t0 = time.perf_counter()
            with engine.Engine(evaluator, cache_dir=cache, n_workers=n) as eng:
                t_start = time.perf_counter() - t0
                s = sweep.run_sweep(case, out=Path(tmp), cache_dir=cache, evaluator=evaluator,
                                    engine=eng, quiet=True)
            data = sweep.read_sweep_h5(s.path)
        wall = s.wall_time_s
        rows.append((n, t_start, wall, wall / s.n_points, float(np.mean(data["wall_time_s"])),
                     s.n_done, s.n_failed))
    print(f"{'workers':>7} {'start [s]':>10} {'sweep wall [s]':>15} {'per point [s]':>14} "
          f"{'eval on worker [s]':>19} {'done':>5} {'failed':>6}")
    for n, ts, w, pp, ev, d, f in rows:
        print(f"{n:>7d} {ts:>10.2f} {w:>15.2f} {pp:>14.3f} {ev:>19.3f} {d:>5d} {f:>6d}")
    if len(rows) >= 2:
        print(f"speed-up {rows[1][0]} workers over {rows[0][0]}: {rows[0][2] / rows[1][2]:.2f}")
    print(f"one point on a worker / standalone: {rows[-1][4] / t_one:.2f} "
          f"({rows[-1][4]:.3f} s vs {t_one:.3f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
