"""DVA tuning checks: Den Hartog theory, exact H-infinity optimum, full-system tuning."""

import numpy as np
import pytest

from vehicle_track.absorber import Absorber
from vehicle_track.dva_tuning import (
    attach_absorber,
    den_hartog,
    den_hartog_fixed_points,
    optimize_two_dof,
    tune_dva,
    two_dof_receptance,
)
from vehicle_track.frf import receptance
from vehicle_track.modal import damped_modes


def local_peaks(a):
    i = np.flatnonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:])) + 1
    return a[i]


def nishihara_asami(mu):
    """Exact H-infinity optimum for an undamped primary (Nishihara & Asami 2002).

    Their damping ratio is relative to the absorber frequency; the paper's xi (relative to the
    primary frequency) is phi times it.
    """
    phi = (2 / (1 + mu)) * np.sqrt(
        2
        * (16 + 23 * mu + 9 * mu**2 + 2 * (2 + mu) * np.sqrt(4 + 3 * mu))
        / (3 * (64 + 80 * mu + 27 * mu**2))
    )
    zeta_a = 0.25 * np.sqrt((8 + 9 * mu - 4 * np.sqrt(4 + 3 * mu)) / (1 + mu))
    return phi, phi * zeta_a


def test_two_dof_receptance_matches_matrix_solution():
    m, k, mu, phi, xi, zp = 3.0, 2e5, 0.08, 0.9, 0.12, 0.03
    wn = np.sqrt(k / m)
    ma = mu * m
    M = np.diag([m, ma])
    ka, ca, cp = ma * (phi * wn) ** 2, 2 * ma * xi * wn, 2 * zp * m * wn
    K = np.array([[k + ka, -ka], [-ka, ka]])
    C = np.array([[cp + ca, -ca], [-ca, ca]])
    W = np.linspace(0.5, 1.5, 37)
    H = receptance(M, C, K, W * wn, [0], [0])[:, 0, 0]
    np.testing.assert_allclose(two_dof_receptance(W, mu, phi, xi, zp), k * H, rtol=1e-12)


@pytest.mark.parametrize("mu", [0.02, 0.1, 0.5])
def test_den_hartog_fixed_points_are_damping_invariant(mu):
    phi, _ = den_hartog(mu)
    wp, wq, h = den_hartog_fixed_points(mu)
    for xi in (1e-3, 0.05, 0.3, 3.0, 300.0):
        a = np.abs(two_dof_receptance(np.array([wp, wq]), mu, phi, xi))
        np.testing.assert_allclose(a, [h, h], rtol=1e-9)


@pytest.mark.parametrize("mu", [0.05, 0.1, 0.3])
def test_den_hartog_equal_peaks(mu):
    # Den Hartog's damping averages the values that put a maximum at P and at Q: the two
    # peaks are equal and sit on the fixed-point height up to that approximation (<0.5 %).
    phi, xi = den_hartog(mu)
    W = np.geomspace(0.5, 1.6, 100_001)
    pk = local_peaks(np.abs(two_dof_receptance(W, mu, phi, xi)))
    assert pk.size == 2
    assert abs(pk[0] / pk[1] - 1) < 5e-3
    h = den_hartog_fixed_points(mu)[2]
    assert np.all(pk >= h * (1 - 1e-6)) and np.all(pk < h * 1.005)


@pytest.mark.parametrize("mu", [0.02, 0.1, 0.5])
def test_optimizer_reproduces_undamped_primary_optima(mu):
    opt = optimize_two_dof(mu, 0.0)
    phi_dh, xi_dh = den_hartog(mu)
    # Den Hartog's tuning is nearly exact; his damping is an approximation (a few %)
    assert opt.phi == pytest.approx(phi_dh, rel=2e-3)
    assert opt.xi == pytest.approx(xi_dh, rel=0.05)
    # the exact closed form
    phi_na, xi_na = nishihara_asami(mu)
    assert opt.phi == pytest.approx(phi_na, rel=1e-5)
    assert opt.xi == pytest.approx(xi_na, rel=1e-3)
    # the optimum cannot beat the fixed-point bound, nor lose to Den Hartog's values
    W = np.geomspace(0.2, 3, 200_001)
    pk_dh = np.abs(two_dof_receptance(W, mu, phi_dh, xi_dh)).max()
    h = den_hartog_fixed_points(mu)[2]
    assert h * (1 - 1e-9) <= opt.peak <= pk_dh * (1 + 1e-9)


def test_optimizer_damped_primary_is_a_local_minimax():
    mu, zp = 0.1, 0.05
    opt = optimize_two_dof(mu, zp)
    W = np.geomspace(0.2, 3, 100_001)

    def peak(p, x):
        return np.abs(two_dof_receptance(W, mu, p, x, zp)).max()

    p0 = peak(opt.phi, opt.xi)
    assert p0 == pytest.approx(opt.peak, rel=1e-6)
    for dp, dx in [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, -1), (1, -1), (-1, 1)]:
        assert peak(opt.phi * (1 + 0.01 * dp), opt.xi * (1 + 0.03 * dx)) > p0
    # primary damping lowers the tuning factor below the undamped optimum (Asami et al. 2002)
    assert opt.phi < optimize_two_dof(mu, 0.0).phi
    assert opt.peak < peak(*den_hartog(mu))


def test_attach_absorber_equals_rank_one_update():
    M = np.diag([4.0, 2.0])
    K = np.array([[3e5, -1e5], [-1e5, 1e5]])
    C = 1e-4 * K
    s = np.array([0.3, 0.7])
    a = Absorber(0.4, 2.5e4, 30.0)
    M2, C2, K2 = attach_absorber(M, C, K, s, a)
    w = 2 * np.pi * np.linspace(10, 80, 50)
    H2 = receptance(M2, C2, K2, w, [0], [0])[:, 0, 0]
    X = receptance(M, C, K, w, np.column_stack([[1.0, 0.0], s]))
    Hbb, Hsb, Hbs, Hss = X[:, 0, 0], X[:, :, 0] @ s, X[:, 0, 1], X[:, :, 1] @ s
    z = a.dynamic_stiffness(w)
    np.testing.assert_allclose(H2, Hbb - Hbs * z * Hsb / (1 + z * Hss), rtol=1e-9)


def test_tune_dva_sdof_matches_two_dof_optimum():
    m, k, zp, ma = 200.0, 8e6, 0.04, 10.0
    wn = np.sqrt(k / m)
    M, K, C = np.array([[m]]), np.array([[k]]), np.array([[2 * zp * m * wn]])
    opt = optimize_two_dof(ma / m, zp)
    for method in ("modal", "full"):
        d = tune_dva(M, C, K, 0, ma, target=0, driving_point=0, method=method, n_freq=3000)
        assert d.mass_ratio == pytest.approx(0.05, rel=1e-12)
        assert d.effective_mass_kg == pytest.approx(m, rel=1e-12)
        assert d.target_damping_ratio == pytest.approx(zp, rel=1e-9)
        assert d.tuning_factor == pytest.approx(opt.phi, rel=2e-3)
        assert d.tuning_damping_ratio == pytest.approx(opt.xi, rel=3e-2)
        a = d.absorber
        assert a.mass_kg == ma and a.host is None
        assert a.stiffness_n_per_m == pytest.approx(ma * (d.tuning_factor * wn) ** 2)
        assert a.damping_n_s_per_m == pytest.approx(2 * ma * d.tuning_damping_ratio * wn)
        # paper eq. 12 against the absorber's own ratio: zeta_a = xi / phi
        assert a.damping_ratio == pytest.approx(d.tuning_damping_ratio / d.tuning_factor)
        assert a.natural_frequency_hz == pytest.approx(d.tuning_factor * wn / (2 * np.pi))
        # peak without absorber: 1 / (2 zp sqrt(1 - zp^2)) static deflections
        assert d.peak_without_m_per_n * k == pytest.approx(
            1 / (2 * zp * np.sqrt(1 - zp**2)), rel=1e-4
        )
        assert d.peak_with_m_per_n * k == pytest.approx(opt.peak, rel=3e-3)
        f1, f2 = d.split_frequency_hz
        fn = wn / (2 * np.pi)
        assert f1 < fn < f2
        assert min(d.split_damping_ratio) > zp
        # both split peaks are below the original one by about the overall reduction
        assert all(
            -d.peak_reduction_db - 0.5 < x <= -d.peak_reduction_db + 1e-9 for x in d.split_peak_db
        )


def test_tune_dva_full_system_checked_by_direct_solution():
    # 3-DOF chain, absorber on DOF 1 targeting mode 0, driving point DOF 0
    M = np.diag([50.0, 20.0, 10.0])
    K = np.array([[3e6, -1e6, 0], [-1e6, 1.5e6, -5e5], [0, -5e5, 5e5]])
    C = 2e-4 * K + 0.5 * M
    md = damped_modes(M, C, K)
    kw = dict(target=0, driving_point=0, modes=md, n_freq=600)
    d_full = tune_dva(M, C, K, 1, 2.0, method="full", **kw)
    d_dh = tune_dva(M, C, K, 1, 2.0, method="den_hartog", **kw)
    d_modal = tune_dva(M, C, K, 1, 2.0, method="modal", **kw)
    # the numerical tuning of the real FRF is at least as good as the closed form
    assert d_full.peak_with_m_per_n <= d_dh.peak_with_m_per_n * (1 + 1e-9)
    assert d_full.peak_with_m_per_n <= d_modal.peak_with_m_per_n * (1 + 1e-9)
    # split modes from the shift-invert eigen-solution equal the dense ones
    M2, C2, K2 = attach_absorber(M, C, K, 1, d_full.absorber)
    md2 = damped_modes(M2, C2, K2)
    for f_split, z_split in zip(d_full.split_frequency_hz, d_full.split_damping_ratio, strict=True):
        j = int(np.argmin(np.abs(md2.frequency_hz - f_split)))
        assert md2.frequency_hz[j] == pytest.approx(f_split, rel=1e-9)
        assert md2.damping_ratio[j] == pytest.approx(z_split, rel=1e-7)
    assert d_full.peak_reduction_db > 3.0
    # direct solution of the augmented system on the same frequencies
    M2, C2, K2 = attach_absorber(M, C, K, 1, d_full.absorber)
    # (a fine grid over the lobe: the tuning's sampled peak is at most the true one, and
    # within the sampling error of its 600-per-band grid below it)
    f = np.geomspace(*d_full.band_hz, 20000)
    H2 = np.abs(receptance(M2, C2, K2, 2 * np.pi * f, [0], [0])[:, 0, 0])
    assert d_full.peak_with_m_per_n <= H2.max() * (1 + 1e-9)
    assert d_full.peak_with_m_per_n >= H2.max() * (1 - 2e-3)


def _sdof_true_peaks(m, c, k, absorber, band):
    """Largest receptance modulus of a 1-DOF primary without and with the absorber on a fine
    grid over ``band`` [Hz] (closed form: the absorber's dynamic stiffness adds to k)."""
    w = 2 * np.pi * np.geomspace(*band, 40000)
    z0 = k + 1j * w * c - w**2 * m
    return np.abs(1 / z0).max(), np.abs(1 / (z0 + absorber.dynamic_stiffness(w))).max()


def test_tuning_cannot_hide_a_split_peak_outside_a_narrow_band():
    # 1-DOF primary at 10 Hz, 5 % damping, mu = 0.1; a narrow search band (+-10 %) puts the
    # split peaks near its edges. Judged only inside that band (check band = search band, the
    # former behaviour) the tuning detunes until a split peak leaves the band and reports a
    # reduction the true FRF does not have; with the default check band it must not.
    m, f_n, zeta = 1.0, 10.0, 0.05
    k = m * (2 * np.pi * f_n) ** 2
    c = 2 * zeta * np.sqrt(k * m)
    M, C, K = np.array([[m]]), np.array([[c]]), np.array([[k]])
    kw = dict(target=0, driving_point=0, band_rel=0.1)
    wide = (f_n / 3, 3 * f_n)
    narrow = tune_dva(M, C, K, 0, 0.1 * m, check_band_rel=0.1, **kw)
    honest = tune_dva(M, C, K, 0, 0.1 * m, **kw)
    p0, p_narrow = _sdof_true_peaks(m, c, k, narrow.absorber, wide)
    _, p_honest = _sdof_true_peaks(m, c, k, honest.absorber, wide)
    true_narrow = 20 * np.log10(p0 / p_narrow)
    true_honest = 20 * np.log10(p0 / p_honest)
    assert narrow.peak_reduction_db > true_narrow + 3.0  # the flaw the check band removes
    # what the default tuning reports is what the FRF does, within the grid's sampling
    assert -honest.net_peak_change_db == pytest.approx(true_honest, abs=0.05)
    # and it is the better absorber: the true peak is lower
    assert true_honest > true_narrow + 2.0
    assert honest.check_band_hz == pytest.approx((f_n / 2, 2 * f_n))
    with pytest.raises(ValueError, match="check_band_rel"):
        tune_dva(M, C, K, 0, 0.1, check_band_rel=0.05, **kw)


def test_bad_arguments():
    with pytest.raises(ValueError, match="mu"):
        den_hartog(0.0)
    with pytest.raises(ValueError, match="method"):
        tune_dva(np.eye(1), None, np.eye(1), 0, 1.0, target=0, driving_point=0, method="x")
    with pytest.raises(ValueError, match="mass_kg"):
        Absorber(-1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="stiffness_n_per_m"):
        Absorber(1.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="damping_n_s_per_m"):
        Absorber(1.0, 1.0, float("nan"))
    with pytest.raises(ValueError, match="host"):
        Absorber(1.0, 1.0, 0.0, host="roof")


def _direct_peak(M, C, K, conn, d, drive, n_freq):
    """Peak of the driving-point receptance of the augmented system in the design's band,
    solved directly (dense LAPACK) on the grid tune_dva uses."""
    M2, C2, K2 = attach_absorber(np.asarray(M), np.asarray(C), np.asarray(K), conn, d.absorber)
    # tune_dva's grid: the check band (default +-1 octave) at n_freq per search band (+-35 %)
    n_check = max(n_freq, int(np.ceil(n_freq * np.log(2.0) / np.log(1.35))))
    f = np.geomspace(*d.check_band_hz, n_check)
    f = f[(f >= d.band_hz[0]) & (f <= d.band_hz[1])]
    return np.abs(receptance(M2, C2, K2, 2 * np.pi * f, [drive], [drive])[:, 0, 0]).max()


@pytest.mark.parametrize("method", ["full", "modal"])
def test_tune_dva_sparse_path_checked_by_direct_solution(method):
    import scipy.sparse as sp

    from tests.vehicle_track.test_frf import banded_system

    n = 160
    M, C, K = banded_system(n, seed=9)
    modes = damped_modes(M, C, K, f_max_hz=15.0, method="dense")
    kw = dict(target=2, driving_point=0, method=method, n_freq=120, modes=modes)
    dd = tune_dva(M, C, K, n // 2, 0.5, solver="dense", **kw)
    ds = tune_dva(M, C, K, n // 2, 0.5, solver="sparse", **kw)
    dsp = tune_dva(sp.csr_array(M), sp.csr_array(C), sp.csr_array(K), n // 2, 0.5, **kw)
    for d in (dd, ds, dsp):
        # each path's reported peak is the augmented system's own peak (a residual check of
        # its answer, independent of the path's linear algebra)
        assert d.peak_with_m_per_n == pytest.approx(_direct_peak(M, C, K, n // 2, d, 0, 120),
                                                    rel=1e-9)
        assert d.peak_without_m_per_n == pytest.approx(dd.peak_without_m_per_n, rel=1e-9)
        # the minimax optimum is flat: the objective agrees to second order, the absorber
        # within the optimizer's stopping tolerance (1e-6 in phi and log xi) times 1e3
        assert d.peak_with_m_per_n == pytest.approx(dd.peak_with_m_per_n, rel=1e-6)
        assert d.absorber.stiffness_n_per_m == pytest.approx(dd.absorber.stiffness_n_per_m,
                                                             rel=1e-3)
        assert d.absorber.damping_n_s_per_m == pytest.approx(dd.absorber.damping_n_s_per_m,
                                                             rel=1e-3)


def test_modal_target_equals_mode_index():
    from vehicle_track.dva_tuning import ModalTarget
    from vehicle_track.modal import effective_mass_stiffness

    M = np.diag([50.0, 20.0, 10.0])
    K = np.array([[3e6, -1e6, 0], [-1e6, 1.5e6, -5e5], [0, -5e5, 5e5]])
    C = 2e-4 * K + 0.5 * M
    md = damped_modes(M, C, K)
    m_eff, k_eff = effective_mass_stiffness(M, K, md.shapes[:, 0], 1)
    t = ModalTarget(md.frequency_hz[0], md.damping_ratio[0], m_eff, k_eff, index=0)
    a = tune_dva(M, C, K, 1, 2.0, target=0, driving_point=0, modes=md, n_freq=400)
    b = tune_dva(M, C, K, 1, 2.0, target=t, driving_point=0, n_freq=400)
    assert a == b  # same inputs to the tuning: the same design, field by field
    with pytest.raises(ValueError, match="effective_mass_kg"):
        ModalTarget(10.0, 0.1, 0.0)
    with pytest.raises(ValueError, match="damping_ratio"):
        ModalTarget(10.0, 1.2, 5.0)
