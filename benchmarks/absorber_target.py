"""Study: which target an absorber should be tuned on, the named mode or its coupled match.

The absorber tables tune each device on its car group's *named* bogie bounce: the vehicle on
the equivalent track (``vehicle_track.named_modes``), whose frequency does not move with the
modal track length (issue 11). The coupled vehicle/track model holds the same shape (MAC match)
at its own frequency, and the driving-point FRF peaks there. Where the two differ, a device
tuned on the named mode can miss the FRF's peak. For each reference car group, location and
mass of the T2000 case this prints both targets and both designs (method "full", the case's
``[modes]`` settings, physical device values): target frequency, effective mass at the device,
f_a, the reduction in the target's lobe, the worst rise elsewhere in the check band, and the
net change of the check band's highest FRF peak (``DvaTuning.net_peak_change_db``), and the
coupled target's frequency again with a modal track twice as long (its robustness).

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/absorber_target.py [--case cases/t2000]

The named target is the default (issue 11, and the paper's Table 2 modes); ``[modes]
absorber_target = "coupled_match"`` tunes on the coupled match instead. This measures what the
choice costs where the coupled model disagrees with its equivalent track (docs/reproduction.md).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

# run as a script: this folder holds a vehicle_track.py benchmark that would shadow the package
_ROOT = Path(__file__).resolve().parents[1]
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _ROOT / "benchmarks"]
sys.path.insert(0, str(_ROOT))

from pipeline import modes as pm  # noqa: E402
from pipeline.case import load_case  # noqa: E402
from vehicle_track.absorber_tables import connection_row, coupled_target  # noqa: E402
from vehicle_track.dva_tuning import tune_dva  # noqa: E402
from vehicle_track.linearize import default_margin_m  # noqa: E402
from vehicle_track.mode_tables import EigenCache, system_builder  # noqa: E402
from vehicle_track.named_modes import named_modes  # noqa: E402
from vehicle_track.t2000 import HALF_MODEL_SHARE, build_t2000  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", default=str(_ROOT / "cases" / "t2000"))
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    case = load_case(Path(args.case))
    sc = case.base
    params = sc.get("modes")
    vehicle, track = build_t2000(sc.get("vehicle")), sc.get("track")
    conf = pm._configuration(sc)
    masses = {"bogie": params.vehicle_dva_masses_kg, "rail": params.track_dva_masses_kg,
              "sleeper": params.track_dva_masses_kg}
    print("| car | location | m_a [kg] | target | f_n [Hz] | m_eff [kg] | f_a [Hz] | "
          "lobe [dB] | rise elsewhere [dB] | net peak change [dB] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    robustness = []
    for g in pm._groups(sc):
        if not g.reference:
            continue
        system = system_builder(vehicle, track, **conf)(g)
        md = EigenCache().modes(system, params.mode_f_max_hz, "auto")
        nm = named_modes(system, g, coupled=md, coupling=params.equivalent_track,
                         f_max_hz=params.mode_f_max_hz)["bogie bounce"]
        drive = system.driving_point_row(g.wheel, params.driving_point)
        for loc, ms in masses.items():
            s = connection_row(system, g, loc)
            share = HALF_MODEL_SHARE[loc]
            for m in ms:
                for name, target in (("named", nm.target(loc)),
                                     ("coupled", coupled_target(system, md, nm.coupled_index,
                                                                s))):
                    d = tune_dva(system.M, system.C, system.K, s, share * m, target=target,
                                 driving_point=drive, method=params.tuning_method,
                                 band_rel=params.band_rel,
                                 check_band_rel=params.check_band_rel)
                    print(f"| {g.car} | {loc} | {m:g} | {name} | {d.target_frequency_hz:.2f} "
                          f"| {d.effective_mass_kg / share:.4g} "
                          f"| {d.absorber.natural_frequency_hz:.2f} "
                          f"| {-d.peak_reduction_db:+.2f} | {d.outside_increase_db:+.2f} "
                          f"| {d.net_peak_change_db:+.2f} |", flush=True)
        # robustness of the coupled target: the modal track twice as long
        x0, x1 = system.track.x_range_m
        long = system_builder(vehicle, track, **conf,
                              margin_m=default_margin_m(track) + (x1 - x0) / 2)(g)
        md2 = EigenCache().modes(long, params.mode_f_max_hz, "auto")
        nm2 = named_modes(long, g, coupled=md2, coupling=params.equivalent_track,
                          f_max_hz=params.mode_f_max_hz)["bogie bounce"]
        robustness.append((g.car, nm.frequency_hz, nm2.frequency_hz, nm.coupled_frequency_hz,
                           nm2.coupled_frequency_hz, nm.mac, nm2.mac))
    print("\n| car | named f [Hz] | named, track x2 [Hz] | coupled match f [Hz] | "
          "coupled, track x2 [Hz] | MAC | MAC, track x2 |")
    print("|---|---|---|---|---|---|---|")
    for car, a, b, c, d, e, f in robustness:
        print(f"| {car} | {a:.2f} | {b:.2f} | {c:.2f} | {d:.2f} | {e:.3f} | {f:.3f} |")
    print(f"\nwall {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
