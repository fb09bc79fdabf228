"""Named modes: the shape rule on a vehicle on springs with known modes, the equivalent track,
and the robustness of the T2000's named bogie bounce to the modal model's track length."""

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from vehicle_track.equivalent_track import TrackAtWheels
from vehicle_track.linearize import TrackModel, linearize
from vehicle_track.modal import damped_modes
from vehicle_track.mode_naming import CarGroup, mac, name_mode
from vehicle_track.named_modes import named_modes
from vehicle_track.vehicle import Link, RigidBody, VehicleDescription, Wheel, assemble

# car body on one bogie (secondary at +/- S), bogie on two wheels (primaries at +/- A), each
# wheel on a vertical spring K_S to ground
MC, IC, MB, IB, MW = 4000.0, 2.0e4, 900.0, 150.0, 500.0
K2, KP, KS, S, A = 1.0e6, 4.0e7, 5.0e7, 0.6, 0.85
GROUP = CarGroup("g", "car", "body", "bogie", 0.0, ("w1", "w2"), "w1")


def vehicle(ground_springs: bool = True) -> VehicleDescription:
    links = [Link("sf", "body", S, "bogie", S, K2 / 2), Link("sr", "body", -S, "bogie", -S, K2 / 2),
             Link("p1", "bogie", A, "w1", A, KP), Link("p2", "bogie", -A, "w2", -A, KP)]
    if ground_springs:
        links += [Link("t1", "w1", A, None, 0.0, KS), Link("t2", "w2", -A, None, 0.0, KS)]
    return VehicleDescription(
        "car on springs",
        (RigidBody("body", MC, IC, 0.0), RigidBody("bogie", MB, IB, 0.0),
         RigidBody("w1", MW, 0.0, A), RigidBody("w2", MW, 0.0, -A)),
        tuple(links), (Wheel("w1", "w1", A, 0.3), Wheel("w2", "w2", -A, 0.3)))


def chains(ks=KS):
    """Hand-built symmetric (z_c, z_b, z_w) and antisymmetric (th_c, th_b, phi_w) chains:
    ``[(f_hz, shape, symmetric)]``; independent of ``vehicle.assemble``."""
    Ms = np.diag([MC, MB, 2 * MW])
    Ks = np.array([[K2, -K2, 0], [-K2, K2 + 2 * KP, -2 * KP], [0, -2 * KP, 2 * KP + 2 * ks]])
    Ma = np.diag([IC, IB, 2 * MW * A**2])
    ka, kp = K2 * S**2, 2 * KP * A**2
    Ka = np.array([[ka, -ka, 0], [-ka, ka + kp, -kp], [0, -kp, kp + 2 * ks * A**2]])
    out = []
    for M, K, sym in ((Ms, Ks, True), (Ma, Ka, False)):
        w2, V = sla.eigh(K, M)
        out += [(np.sqrt(w2[i]) / (2 * np.pi), V[:, i], sym) for i in range(3)]
    return sorted(out, key=lambda t: t[0])


def expected_label(shape, sym):
    """The paper's names from a chain eigenvector: car body dominant, else the wheels in phase
    with the bogie (bounce / pitch) or against it (axle hop)."""
    m = np.array([MC, MB, 2 * MW]) if sym else np.array([IC, IB, 2 * MW * A**2])
    e = m * shape**2
    if e[0] > e[1] and e[0] > e[2]:
        return "car bounce" if sym else "car pitch"
    if shape[1] * shape[2] > 0:
        return "bogie bounce" if sym else "bogie pitch"
    return "axle hop"


def test_vehicle_on_springs_modes_named_as_their_analytic_shapes():
    vm = assemble(vehicle())
    md = damped_modes(vm.mass, None, vm.stiffness)
    ref = chains()
    np.testing.assert_allclose(md.frequency_hz, [r[0] for r in ref], rtol=1e-10)
    got = [name_mode(vm.description, vm.full_dof_labels, vm.transform @ md.shapes[:, j],
                     [GROUP]).label for j in range(md.n_modes)]
    want = [expected_label(shape, sym) for _, shape, sym in ref]
    assert want == ["car pitch", "car bounce", "bogie bounce", "bogie pitch", "axle hop",
                    "axle hop"]  # these parameters give every kind once, two axle hops
    assert got == want


def test_named_modes_on_a_massless_spring_track_equal_the_vehicle_on_springs():
    # track: one massless DOF under each wheel on a spring K_T to ground; with the contact
    # spring in series the wheel sees KS exactly, at every frequency: the named modes are the
    # analytic modes of the vehicle on springs (fixed point at the first iteration)
    kh = 9.0e8
    kt = 1.0 / (1.0 / KS - 1.0 / kh)
    x = np.array([10.0 + A, 10.0 - A])
    rows = np.eye(2)
    track = TrackModel(sp.csr_array((2, 2)), sp.csr_array((2, 2)), sp.diags_array([kt, kt]),
                       lambda xx: rows[int(np.argmin(np.abs(x - xx)))], lambda xx: 0,
                       ("t1", "t2"), (0.0, 20.0))
    vm = assemble(vehicle(ground_springs=False))
    loads = np.array([3e4, 3e4])
    ch = kh / (1.5 * loads[0] ** (1 / 3))  # C_H with k_H = 1.5 C_H^(2/3) F^(1/3) = kh
    system = linearize(vm, track, 10.0, ch ** 1.5, wheel_loads_n=loads)
    np.testing.assert_allclose(system.contact_stiffness_n_per_m, kh, rtol=1e-12)
    nm = named_modes(system, GROUP, f_max_hz=300.0)
    ref = chains()
    by_label = {}
    for f, shape, sym in ref:
        by_label.setdefault(expected_label(shape, sym), []).append(f)
    for lab, m in nm.items():
        assert m.found and m.label == lab
        assert m.frequency_hz == pytest.approx(min(by_label[lab]), rel=1e-9)
        assert m.damping_ratio == pytest.approx(0.0, abs=1e-12)
        assert m.vehicle_energy_fraction == pytest.approx(1.0)  # massless track
    # effective mass at the bogie centre of the bounce mode: sum m |psi|^2 / |psi_b|^2
    f_bb, shape_bb = next((f, s_) for f, s_, sym in ref
                          if expected_label(s_, sym) == "bogie bounce")
    m_eff = (MC * shape_bb[0] ** 2 + MB * shape_bb[1] ** 2 + 2 * MW * shape_bb[2] ** 2) \
        / shape_bb[1] ** 2
    assert nm["bogie bounce"].effective_mass_kg("bogie") == pytest.approx(m_eff, rel=1e-9)


def test_track_at_wheels_closed_form():
    # one-mass track per wheel, the two masses coupled by a spring: H = N Z^-1 N^T
    m, k, c, kc, kh = 300.0, 4e7, 6e4, 1e7, 8e8
    M = sp.diags_array([m, m])
    K = sp.csr_array(np.array([[k + kc, -kc], [-kc, k + kc]]))
    C = sp.diags_array([c, c])
    for coupling in ("matrix", "point"):
        t = TrackAtWheels(M, C, K, np.eye(2), [kh, kh], coupling)
        w = 2 * np.pi * 37.0
        Z = K.toarray() + 1j * w * C.toarray() - w * w * M.toarray()
        H = np.linalg.inv(Z)
        np.testing.assert_allclose(t.receptance(w), H, rtol=1e-12)
        Hc = H if coupling == "matrix" else np.diag(np.diag(H))
        Kw = np.linalg.inv(Hc + np.eye(2) / kh)
        np.testing.assert_allclose(t.dynamic_stiffness(w), Kw, rtol=1e-12)
        ke, ce = t.equivalent(w)
        np.testing.assert_allclose(ke + 1j * w * ce, Kw, rtol=1e-12)
        z = np.array([1e-3, -2e-4 + 1e-4j])
        u = t.track_response(w, z)
        np.testing.assert_allclose(Z @ u, Kw @ z, rtol=1e-12)  # the rail takes K_w z
        if coupling == "matrix":  # contact force = k_H (wheel - rail): consistent
            np.testing.assert_allclose(Kw @ z, kh * (z - u), rtol=1e-10)
    with pytest.raises(ValueError, match="coupling"):
        TrackAtWheels(M, C, K, np.eye(2), [kh, kh], "diagonal")


def test_mac_scaling_and_orthogonality():
    a = np.array([1.0, 2.0, -0.5])
    w = np.array([2.0, 1.0, 4.0])
    assert mac(a, (3 - 2j) * a, w) == pytest.approx(1.0)
    b = np.array([2.0, -2.0, 0.0])  # w-orthogonal to a: 4 - 4 + 0
    assert mac(a, b, w) == pytest.approx(0.0, abs=1e-15)
    assert mac(a, np.zeros(3)) == 0.0


@pytest.mark.parametrize("group_index", [0, 1])
def test_t2000_named_bogie_bounce_robust_to_modal_track_length(group_index):
    """Doubling the modal model's track length (the issue's 15.6 -> 22.4 Hz jump of the former
    energy-share target) changes the named bogie bounce by < 1 % and its effective mass at the
    bogie by < 5 % (measured: 1e-5 and 1.5e-5)."""
    from vehicle_track.linearize import default_margin_m
    from vehicle_track.mode_tables import EigenCache, system_builder
    from vehicle_track.named_modes import match_coupled
    from vehicle_track.t2000 import T2000Params, build_t2000, car_groups
    from vehicle_track.track import TrackParams

    vp = T2000Params()
    tp = TrackParams(elements_per_bay=2, end_zone_length_m=3.0)
    g = car_groups(vp)[group_index]
    margin = default_margin_m(tp)
    res = []
    for extra in (0.0, 1.0):
        s0 = system_builder(build_t2000(vp), tp, sleeper_offset_m=0.36, margin_m=margin)(g)
        length = s0.track.x_range_m[1] - s0.track.x_range_m[0]
        s = system_builder(build_t2000(vp), tp, sleeper_offset_m=0.36,
                           margin_m=margin + extra * length / 2)(g)
        assert s.track.x_range_m[1] - s.track.x_range_m[0] == pytest.approx(
            (1 + extra) * length, abs=tp.sleeper_spacing_m)
        m = named_modes(s, g, labels=("bogie bounce",))["bogie bounce"]
        m = match_coupled(m, s, EigenCache().modes(s, 100.0), g)
        assert m.found and m.mac > 0.9
        res.append(m)
    assert res[1].frequency_hz == pytest.approx(res[0].frequency_hz, rel=0.01)
    assert res[1].effective_mass_kg("bogie") == pytest.approx(res[0].effective_mass_kg("bogie"),
                                                              rel=0.05)
