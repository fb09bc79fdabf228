"""The absorber's target: the named bogie bounce or its match in the coupled model."""

import pytest

from vehicle_track.absorber_tables import half_model_absorber_rows
from vehicle_track.linearize import default_margin_m
from vehicle_track.mode_tables import EigenCache, ModesParams, system_builder
from vehicle_track.named_modes import named_modes
from vehicle_track.t2000 import T2000Params, build_t2000, car_groups
from vehicle_track.track import TrackParams


def _rows(target: str, extra_length: float = 0.0):
    vp = T2000Params()
    tp = TrackParams(elements_per_bay=2, end_zone_length_m=3.0)
    groups = car_groups(vp)
    margin = default_margin_m(tp)
    b0 = system_builder(build_t2000(vp), tp, sleeper_offset_m=0.36, margin_m=margin)
    length = 0.0
    if extra_length:
        s0 = b0(groups[1])
        length = s0.track.x_range_m[1] - s0.track.x_range_m[0]
    build = system_builder(build_t2000(vp), tp, sleeper_offset_m=0.36,
                           margin_m=margin + extra_length * length / 2)
    params = ModesParams(vehicle_dva_masses_kg=(50.0,), track_dva_masses_kg=(),
                         absorber_target=target)
    rows, _ = half_model_absorber_rows(build, [g for g in groups if g.car == "central"],
                                       params, locations=("bogie",))
    return build, groups, rows


@pytest.fixture(scope="module")
def central():
    return {t: _rows(t) for t in ("named", "coupled_match")}


def test_coupled_match_target_is_the_coupled_mode(central):
    build, groups, rows = central["coupled_match"]
    g = next(g for g in groups if g.car == "central")
    s = build(g)
    nm = named_modes(s, g, coupled=EigenCache().modes(s, 200.0),
                     labels=("bogie bounce",))["bogie bounce"]
    (row,) = rows
    assert nm.mac > 0.9
    assert row["target_frequency_hz"] == pytest.approx(nm.coupled_frequency_hz, rel=1e-9)
    (named_row,) = central["named"][2]
    assert named_row["target_frequency_hz"] == pytest.approx(nm.frequency_hz, rel=1e-9)


def test_coupled_match_hits_the_peak_the_named_target_misses(central):
    # the central car's named bogie bounce (equivalent track) lies well above its coupled
    # match, where the driving-point FRF peaks: a device tuned on the named mode raises the
    # check band's highest peak, the one tuned on the coupled match lowers it
    (named,) = central["named"][2]
    (coupled,) = central["coupled_match"][2]
    assert coupled["target_frequency_hz"] < 0.8 * named["target_frequency_hz"]
    assert coupled["net_peak_change_db"] < 0.0 < named["net_peak_change_db"]


def test_coupled_match_target_robust_to_modal_track_length(central):
    (a,) = central["coupled_match"][2]
    (b,) = _rows("coupled_match", extra_length=1.0)[2]
    assert b["target_frequency_hz"] == pytest.approx(a["target_frequency_hz"], rel=0.01)
    assert b["effective_mass_kg"] == pytest.approx(a["effective_mass_kg"], rel=0.05)


def test_absorber_target_and_check_band_refused_when_wrong():
    from pipeline import config

    with pytest.raises(config.ConfigError) as err:
        config.build(ModesParams, {"absorber_target": "peak"})
    assert [p.path for p in err.value.problems] == ["absorber_target"]
    with pytest.raises(config.ConfigError) as err:
        config.build(ModesParams, {"check_band_rel": 0.2})
    assert [p.path for p in err.value.problems] == ["check_band_rel"]
    assert "expected check_band_rel >= band_rel" in str(err.value)


def test_targets_shared_between_calls_give_the_same_designs():
    # a second call with other masses reuses the systems and target modes (no new build) and
    # tunes exactly as a call on its own
    vp = T2000Params()
    tp = TrackParams(elements_per_bay=2, end_zone_length_m=3.0)
    groups = [g for g in car_groups(vp) if g.car == "central"]
    base = system_builder(build_t2000(vp), tp, sleeper_offset_m=0.36)
    builds = []

    def build(g):
        builds.append(g.name)
        return base(g)

    targets: dict = {}
    p50 = ModesParams(vehicle_dva_masses_kg=(50.0,), track_dva_masses_kg=())
    p80 = ModesParams(vehicle_dva_masses_kg=(80.0,), track_dva_masses_kg=())
    half_model_absorber_rows(build, groups, p50, locations=("bogie",), targets=targets)
    shared, _ = half_model_absorber_rows(build, groups, p80, locations=("bogie",),
                                         targets=targets)
    assert builds == [groups[0].name]
    alone, _ = half_model_absorber_rows(base, groups, p80, locations=("bogie",))
    assert shared == alone
