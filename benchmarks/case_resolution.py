"""Study: is the T2000 case's resolution converged? Its results against a finer run.

``cases/t2000/case.toml`` chooses step one's time step and the soil transfer functions' length
(``simulation.dt_s``, ``soil.model.duration_s``) coarser than the library's defaults, to keep
``make case-t2000`` fast. This runs the whole case twice, as it is and with the finer
reference resolution (the library defaults: 20 us, 2 s; or ``--set`` overrides of your own),
and prints, over every scenario and receiver, the largest relative change of each measure of
``post.h5`` (MTVV, PPV, KB_Fmax, the ratios to the baseline, VdB in dB, the peak contact
force) and the relative L2 difference of the velocity records at the nearest and the farthest
receiver.

    .venv/bin/python benchmarks/case_resolution.py                 # both runs, ~6 min
    .venv/bin/python benchmarks/case_resolution.py --reference OUT --candidate OUT2  # compare

Options: ``--reference DIR`` / ``--candidate DIR`` reuse finished outputs of the two runs;
``--set KEY=VALUE`` (repeatable) replaces the reference's overrides.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
#: The reference resolution: the library's defaults (vehicle_track.simulate.SimulationParams,
#: soil_fem.profile's model duration), finer than the case's.
REFERENCE_SETS = ("simulation.dt_s=2e-5", "soil.model.duration_s=2.0")
#: post.h5 measures compared (per scenario, per receiver unless a scalar).
MEASURES = ("mtvv_m_per_s", "ppv_m_per_s", "kb_fmax_m_per_s", "reduction_ratio", "ppv_ratio",
            "vdb", "peak_contact_force_n")


def run_case(out: Path, sets: list[str]) -> float:
    """``python -m pipeline run cases/t2000`` into ``out`` with ``sets``; its wall time [s]."""
    cmd = [sys.executable, "-m", "pipeline", "run", str(ROOT / "cases" / "t2000"),
           "--out", str(out)]
    for s in sets:
        cmd += ["--set", s]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, cwd=ROOT, env={**os.environ, "OMP_NUM_THREADS": "1"})
    return time.perf_counter() - t0


def compare(reference: Path, candidate: Path) -> list[str]:
    """Lines of the comparison of two runs' ``post.h5`` (see the module docstring)."""
    lines = []
    with h5py.File(reference / "post.h5") as a, h5py.File(candidate / "post.h5") as b:
        scenarios = list(a["scenarios"])
        for key in MEASURES:
            worst, where = 0.0, ""
            for s in scenarios:
                x = np.atleast_1d(a[f"scenarios/{s}/{key}"][()]).astype(float)
                y = np.atleast_1d(b[f"scenarios/{s}/{key}"][()]).astype(float)
                if key == "vdb":
                    d = np.abs(y - x)
                else:
                    ok = np.isfinite(x) & (np.abs(x) > 0)
                    d = np.abs(y[ok] / x[ok] - 1.0)
                if d.size and float(d.max()) > worst:
                    worst, where = float(d.max()), f"{s}, receiver {int(np.argmax(d))}"
            unit = "dB" if key == "vdb" else "(relative)"
            lines.append(f"{key:22s} largest change {worst:.2e} {unit}  [{where}]")
        for s in scenarios:
            x = a[f"scenarios/{s}/velocity_m_per_s"][()]
            y = b[f"scenarios/{s}/velocity_m_per_s"][()]
            n = min(len(x), len(y))
            e = np.linalg.norm(y[:n] - x[:n], axis=0) / np.linalg.norm(x[:n], axis=0)
            lines.append(f"  {s:20s} velocity, relative L2 difference: nearest receiver "
                         f"{e[0]:.2e}, farthest {e[-1]:.2e}")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reference", type=Path, help="finished outputs of the reference run")
    ap.add_argument("--candidate", type=Path, help="finished outputs of the case as it is")
    ap.add_argument("--set", dest="sets", action="append",
                    help="reference overrides (default: " + ", ".join(REFERENCE_SETS) + ")")
    args = ap.parse_args(argv)
    sets = list(args.sets or REFERENCE_SETS)
    with tempfile.TemporaryDirectory(prefix="railvib-resolution-") as tmp:
        ref, cand = args.reference, args.candidate
        if ref is None:
            ref = Path(tmp) / "reference"
            print(f"reference run ({', '.join(sets)}): {run_case(ref, sets):.1f} s", flush=True)
        if cand is None:
            cand = Path(tmp) / "candidate"
            print(f"the case as it is: {run_case(cand, []):.1f} s", flush=True)
        print("\n".join(compare(ref, cand)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
