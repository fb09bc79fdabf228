"""Tuning of a dynamic vibration absorber (DVA) on one mode of a linear system.

Kouroussis et al. (2019), section 4.1: each mode n of the primary system is treated as a
single DOF with the effective mass and stiffness seen at the connection point (eq. 10),
``mu = m_a / m_eff``, tuning factor ``phi = w_a / w_n`` and absorber damping ratio
``xi = c_a / (2 m_a w_n)`` (eq. 12). Three ways to choose (phi, xi):

- ``"den_hartog"``: the closed form for an undamped primary (Den Hartog 1985),
  ``phi = 1/(1+mu)``, ``xi = sqrt(3 mu / (8 (1+mu)^3))``;
- ``"modal"``: numerical minimax of the peak of the two-DOF modal model including the
  primary's own modal damping ratio;
- ``"full"``: numerical minimax of the peak of the full system's driving-point receptance in
  a band around the target mode, with the absorber added exactly through its dynamic stiffness
  (rank-one update of the primary receptances, no approximation).

The target is a mode of the system (an index into its modes) or a :class:`ModalTarget` (the
mode's natural frequency, damping ratio and effective mass at the connection point, e.g. a
named mode from :mod:`vehicle_track.named_modes`). Sparse systems stay sparse.
:func:`tune_dva` returns a :class:`DvaTuning`: the tuned
:class:`~vehicle_track.absorber.Absorber` (eq. 12, :meth:`Absorber.tuned`) and what the tuning
measured.

See ``docs/theory/modes_dva.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.optimize import minimize_scalar

from vehicle_track.absorber import Absorber
from vehicle_track.frf import receptance
from vehicle_track.modal import (
    DofGroup,
    ModalResult,
    connection_vector,
    damped_modes,
    damped_modes_near,
    effective_mass_stiffness,
    energy_fractions,
)

__all__ = [
    "den_hartog",
    "den_hartog_fixed_points",
    "two_dof_receptance",
    "optimize_two_dof",
    "attach_absorber",
    "DvaTuning",
    "ModalTarget",
    "tune_dva",
    "TUNING_METHODS",
]

TUNING_METHODS = ("den_hartog", "modal", "full")


def _mck(M, C, K):
    """(M, C, K) as CSR sparse arrays when any is sparse, else dense float arrays;
    ``C=None`` means undamped."""
    if any(sp.issparse(A) for A in (M, C, K)):
        n = M.shape[0]
        return (sp.csr_array(M, dtype=float),
                sp.csr_array((n, n)) if C is None else sp.csr_array(C, dtype=float),
                sp.csr_array(K, dtype=float))
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    C = np.zeros_like(M) if C is None else np.asarray(C, dtype=float)
    return M, C, K


def _check_mu(mu: float) -> float:
    mu = float(mu)
    if not (np.isfinite(mu) and mu > 0):
        raise ValueError(f"mass ratio mu must be > 0 [-], got {mu}")
    return mu


def den_hartog(mu: float) -> tuple[float, float]:
    """Den Hartog's optimal tuning of a damped DVA on an undamped primary.

    Parameters
    ----------
    mu : float
        Mass ratio ``m_a / m_eff`` [-].

    Returns
    -------
    phi_opt : float
        Tuning factor ``w_a / w_n = 1 / (1 + mu)`` [-].
    xi_opt : float
        Damping ratio ``c_a / (2 m_a w_n) = sqrt(3 mu / (8 (1 + mu)^3))`` [-].
    """
    mu = _check_mu(mu)
    return 1.0 / (1.0 + mu), float(np.sqrt(3.0 * mu / (8.0 * (1.0 + mu) ** 3)))


def den_hartog_fixed_points(mu: float) -> tuple[float, float, float]:
    """Fixed points P, Q of the undamped-primary FRF at Den Hartog's tuning.

    At ``phi = 1/(1+mu)`` every absorber damping gives the same amplitude at two frequency
    ratios, ``Omega^2 = (1 -/+ sqrt(mu / (2 + mu))) / (1 + mu)``, and both amplitudes equal
    ``sqrt(1 + 2/mu)`` (in units of the static deflection ``F / k_eff``).

    Parameters
    ----------
    mu : float
        Mass ratio [-].

    Returns
    -------
    omega_p, omega_q : float
        Frequency ratios of P (below) and Q (above) [-].
    amplitude : float
        Common normalized amplitude ``k_eff |X| / |F|`` [-].
    """
    mu = _check_mu(mu)
    r = np.sqrt(mu / (2.0 + mu))
    return (
        float(np.sqrt((1.0 - r) / (1.0 + mu))),
        float(np.sqrt((1.0 + r) / (1.0 + mu))),
        float(np.sqrt(1.0 + 2.0 / mu)),
    )


def two_dof_receptance(omega_ratio, mu: float, phi: float, xi: float, zeta_p: float = 0.0):
    """Normalized receptance ``k_eff X / F`` of a modal primary carrying a DVA.

    Primary: mass ``m``, stiffness ``k = m w_n^2``, damping ``2 zeta_p m w_n``; absorber
    ``m_a = mu m``, ``k_a = m_a (phi w_n)^2``, ``c_a = 2 m_a xi w_n`` (paper eq. 12). With
    ``zeta_p = 0`` the modulus is the paper's eq. (11) times ``k_eff``.

    Parameters
    ----------
    omega_ratio : float or ndarray
        Forcing frequency ratio ``Omega = w / w_n`` [-].
    mu, phi, xi : float
        Mass ratio, tuning factor, absorber damping ratio [-].
    zeta_p : float
        Modal damping ratio of the primary [-].

    Returns
    -------
    complex or ndarray of complex
        ``k_eff X / F`` [-] (time dependence ``e^{+j w t}``).
    """
    W = np.asarray(omega_ratio, dtype=float)
    za = phi**2 + 2j * xi * W  # absorber spring + damper over k_eff / mu
    return 1.0 / (1.0 + 2j * zeta_p * W - W**2 - mu * W**2 * za / (za - W**2))


def _peak_on_grid(f, grid: np.ndarray, n_refine: int = 3) -> float:
    """Maximum of a smooth positive 1-D function: dense grid, then local refinement."""
    v = f(grid)
    i_loc = np.flatnonzero((v[1:-1] >= v[:-2]) & (v[1:-1] >= v[2:])) + 1
    best = float(v.max())
    if i_loc.size == 0:
        return best
    top = i_loc[np.argsort(v[i_loc])[::-1][:n_refine]]
    for i in top:
        res = minimize_scalar(
            lambda x: -float(f(np.array([x]))[0]),
            bounds=(grid[i - 1], grid[i + 1]),
            method="bounded",
            options={"xatol": 1e-10 * grid[i]},
        )
        best = max(best, -float(res.fun))
    return best


@dataclass(frozen=True)
class TwoDofOptimum:
    """Minimax tuning of the two-DOF modal model.

    Parameters
    ----------
    phi : float
        Optimal tuning factor ``w_a / w_n`` [-].
    xi : float
        Optimal absorber damping ratio ``c_a / (2 m_a w_n)`` [-].
    peak : float
        Minimized peak of ``k_eff |X / F|`` [-].
    """

    phi: float
    xi: float
    peak: float


def _nested_minimax(
    objective,
    phi0: float,
    xi0: float,
    rel_span: float = 0.35,
    xi_span: float = 4.0,
    tol=1e-7,
):
    """Minimize ``objective(phi, xi)`` by nested bounded Brent searches (phi outer, log xi inner).

    The peak of the primary FRF is a continuous, piecewise-smooth function of (phi, xi) with a
    kink along the equal-peak ridge; golden-section/Brent steps stay robust on it, unlike
    gradient methods. Search box: ``phi0 (1 -/+ rel_span)`` and ``xi0 / xi_span .. xi0 xi_span``.
    """
    lx0 = np.log(xi0)
    lspan = np.log(xi_span)

    def inner(phi):
        res = minimize_scalar(
            lambda lx: objective(phi, np.exp(lx)),
            bounds=(lx0 - lspan, lx0 + lspan),
            method="bounded",
            options={"xatol": tol},
        )
        return float(res.fun), float(np.exp(res.x))

    res = minimize_scalar(
        lambda p: inner(p)[0],
        bounds=(phi0 * (1.0 - rel_span), phi0 * (1.0 + rel_span)),
        method="bounded",
        options={"xatol": tol * phi0},
    )
    phi = float(res.x)
    peak, xi = inner(phi)
    return phi, xi, peak


def _grid_then_local_minimax(objective, phi0: float, xi0: float, n: int = 11, tol=1e-6):
    """Coarse grid over ``phi0 [0.8, 1.25]`` x ``xi0 [1/2, 2]`` (log), then nested Brent
    searches in the grid cell around the best node: guards against the local minima that
    neighbouring modes create in the full-system objective. The box keeps the result a
    correction of the modal optimum (a tuned absorber), not a heavy damper that merely pushes
    the resonance out of the compared band."""
    phis = phi0 * np.geomspace(0.8, 1.25, n)
    xis = xi0 * np.geomspace(0.5, 2.0, n)
    vals = np.array([[objective(p, x) for x in xis] for p in phis])
    i, j = np.unravel_index(int(np.argmin(vals)), vals.shape)
    dphi = float(phis[1] / phis[0]) - 1.0
    dxi = float(xis[1] / xis[0])
    p2, x2, pk2 = _nested_minimax(objective, phis[i], xis[j], rel_span=dphi, xi_span=dxi, tol=tol)
    if pk2 <= vals[i, j]:
        return p2, x2, pk2
    return float(phis[i]), float(xis[j]), float(vals[i, j])


def optimize_two_dof(mu: float, zeta_p: float = 0.0, *, n_grid: int = 1500) -> TwoDofOptimum:
    """Minimax (H-infinity) tuning of a DVA on a damped single-mode primary.

    Minimizes ``max_Omega k_eff |X/F|`` over (phi, xi), starting from Den Hartog's values.

    Parameters
    ----------
    mu : float
        Mass ratio [-].
    zeta_p : float
        Modal damping ratio of the primary [-], ``0 <= zeta_p < 1``.
    n_grid : int
        Frequency points used to locate the peaks before local refinement.

    Returns
    -------
    TwoDofOptimum
    """
    mu = _check_mu(mu)
    if not 0.0 <= zeta_p < 1.0:
        raise ValueError(f"zeta_p must be in [0, 1) [-], got {zeta_p}")
    phi0, xi0 = den_hartog(mu)
    grid = np.geomspace(0.2, 3.0, int(n_grid))

    def peak(phi, xi):
        return _peak_on_grid(lambda W: np.abs(two_dof_receptance(W, mu, phi, xi, zeta_p)), grid)

    phi, xi, pk = _nested_minimax(peak, phi0, xi0)
    return TwoDofOptimum(phi=phi, xi=xi, peak=pk)


def attach_absorber(M, C, K, connection, absorber: Absorber):
    """Add an absorber (one extra DOF, last) connected to the point ``s @ x`` of a system.

    Parameters
    ----------
    M, C, K : ndarray or sparse, shape (n, n)
        Primary matrices [kg], [N s/m], [N/m].
    connection : int or ndarray, shape (n,)
        Connection DOF or interpolation vector (e.g. rail shape functions at x); it says where
        the absorber sits (``absorber.host`` is not read).
    absorber : Absorber
        Its mass [kg], stiffness [N/m] and damping [N s/m].

    Returns
    -------
    M2, C2, K2 : ndarray or scipy.sparse.csr_array, shape (n + 1, n + 1)
        Matrices of the system with the absorber (sparse when the input is); its vertical
        displacement is DOF ``n``.
    """
    m_a, k_a, c_a = absorber.mass_kg, absorber.stiffness_n_per_m, absorber.damping_n_s_per_m
    M, C, K = _mck(M, C, K)
    n = M.shape[0]
    s = connection_vector(connection, n)
    a = np.concatenate([-s, [1.0]])  # relative displacement absorber - connection
    if sp.issparse(M):
        a_s = sp.csr_array(a[None, :])
        aa = sp.csr_array(a_s.T @ a_s)
        e = sp.csr_array(([m_a], ([n], [n])), shape=(n + 1, n + 1))

        def grow(A):
            return sp.csr_array(sp.block_diag([A, sp.csr_array((1, 1))], format="csr"))

        return (grow(M) + e, grow(C) + c_a * aa, grow(K) + k_a * aa)
    M2 = np.zeros((n + 1, n + 1))
    M2[:n, :n] = M
    M2[n, n] = m_a
    C2 = np.zeros((n + 1, n + 1))
    C2[:n, :n] = C
    C2 += c_a * np.outer(a, a)
    K2 = np.zeros((n + 1, n + 1))
    K2[:n, :n] = K
    K2 += k_a * np.outer(a, a)
    return M2, C2, K2


@dataclass(frozen=True)
class DvaTuning:
    """What :func:`tune_dva` gives: the tuned absorber and its effect on the receptance.

    Parameters
    ----------
    absorber : Absorber
        The tuned absorber: ``m_a``, ``k_a = m_a (phi w_n)^2``, ``c_a = 2 m_a xi w_n``
        (``host`` None: the connection vector says where it sits).
    method : str
        Tuning method (one of :data:`TUNING_METHODS`).
    target_index : int
        Index of the target mode in the primary's :class:`ModalResult` (for a
        :class:`ModalTarget`: its ``index``, -1 when it has none).
    target_frequency_hz : float
        Undamped natural frequency of the target mode ``f_n`` [Hz].
    target_damping_ratio : float
        Its modal damping ratio [-].
    effective_mass_kg : float
        ``m_eff`` at the connection point [kg].
    effective_stiffness_n_per_m : float
        ``k_eff`` at the connection point [N/m].
    band_hz : tuple of float
        Frequency band in which peaks are compared [Hz]: the lobe of the driving-point
        receptance (without absorber) around the target, between its neighbouring valleys,
        within ``f_n / (1 + band_rel) .. f_n (1 + band_rel)``.
    check_band_hz : tuple of float
        Band in which the absorber's side effects are measured [Hz]:
        ``f_n / (1 + check_band_rel) .. f_n (1 + check_band_rel)`` (see ``outside_increase_db``).
    peak_without_m_per_n : float
        Largest driving-point receptance modulus in the band without absorber [m/N].
    peak_with_m_per_n : float
        Same with the absorber [m/N].
    peak_reduction_db : float
        ``20 log10(peak_without / peak_with)`` [dB] (positive: reduction).
    split_frequency_hz : tuple of float
        Undamped natural frequencies of the two modes the target splits into [Hz].
    split_damping_ratio : tuple of float
        Their damping ratios [-].
    split_peak_db : tuple of float
        Driving-point receptance at each split mode's local peak relative to the peak without
        absorber, ``20 log10(|H_with| / peak_without)`` [dB] (NaN if no local peak found).
    outside_increase_db : float
        Largest increase of the receptance outside the band but inside ``check_band_hz``,
        relative to the peak without absorber:
        ``20 log10(1 + max(|H_with| - |H_without|, 0) / peak_without)`` [dB] (0: none). A split
        peak pushed out of the target's lobe shows here, not in ``peak_reduction_db``.
    net_peak_change_db : float
        ``20 log10(max |H_with| / max |H_without|)`` over the whole ``check_band_hz`` [dB]
        (negative: the highest peak near the target is lower with the absorber).
    """

    absorber: Absorber
    method: str
    target_index: int
    target_frequency_hz: float
    target_damping_ratio: float
    effective_mass_kg: float
    effective_stiffness_n_per_m: float
    band_hz: tuple[float, float]
    peak_without_m_per_n: float
    peak_with_m_per_n: float
    peak_reduction_db: float
    split_frequency_hz: tuple[float, float]
    split_damping_ratio: tuple[float, float]
    split_peak_db: tuple[float, float]
    outside_increase_db: float = 0.0
    check_band_hz: tuple[float, float] = (np.nan, np.nan)
    net_peak_change_db: float = np.nan

    @property
    def mass_ratio(self) -> float:
        """``mu = m_a / m_eff`` [-]."""
        return float(self.absorber.mass_kg / self.effective_mass_kg)

    @property
    def tuning_factor(self) -> float:
        """``phi = f_a / f_n`` [-]."""
        return float(self.absorber.natural_frequency_hz / self.target_frequency_hz)

    @property
    def tuning_damping_ratio(self) -> float:
        """``xi = c_a / (2 m_a w_n)`` [-] (paper eq. 12: relative to the target frequency;
        the absorber's own ratio is ``absorber.damping_ratio = xi / phi``)."""
        a = self.absorber
        return float(a.damping_n_s_per_m / (2 * a.mass_kg * 2 * np.pi * self.target_frequency_hz))


@dataclass(frozen=True)
class ModalTarget:
    """A target mode given by its modal values at the absorber's connection point.

    Parameters
    ----------
    frequency_hz : float
        Undamped natural frequency ``f_n`` [Hz], > 0.
    damping_ratio : float
        Modal damping ratio ``zeta_n`` [-], in [0, 1).
    effective_mass_kg : float
        Effective mass ``m_eff`` at the connection point [kg], > 0 (paper eq. 10).
    effective_stiffness_n_per_m : float, optional
        ``k_eff`` at the connection point [N/m]; default ``m_eff (2 pi f_n)^2``.
    index : int
        Index of the matching mode of the system, reported in ``DvaTuning.target_index``
        (-1: none).
    """

    frequency_hz: float
    damping_ratio: float
    effective_mass_kg: float
    effective_stiffness_n_per_m: float | None = None
    index: int = -1

    def __post_init__(self):
        if not (np.isfinite(self.frequency_hz) and self.frequency_hz > 0):
            raise ValueError(f"frequency_hz must be > 0 [Hz], got {self.frequency_hz}")
        if not 0.0 <= self.damping_ratio < 1.0:
            raise ValueError(f"damping_ratio must be in [0, 1) [-], got {self.damping_ratio}")
        if not (np.isfinite(self.effective_mass_kg) and self.effective_mass_kg > 0):
            raise ValueError(f"effective_mass_kg must be > 0 [kg], got {self.effective_mass_kg}")


def _lobe(f_hz: np.ndarray, amp: np.ndarray, f_n: float) -> tuple[int, int]:
    """Index range of the FRF lobe around the local maximum nearest ``f_n``.

    The lobe runs from the valley (local minimum) below that maximum to the valley above it,
    or to the grid ends. Without an interior maximum the whole grid is returned.
    """
    i_pk = np.flatnonzero((amp[1:-1] >= amp[:-2]) & (amp[1:-1] >= amp[2:])) + 1
    if i_pk.size == 0:
        return 0, amp.size - 1
    ip = int(i_pk[np.argmin(np.abs(np.log(f_hz[i_pk] / f_n)))])
    i0 = ip
    while i0 > 0 and amp[i0 - 1] <= amp[i0]:
        i0 -= 1
    i1 = ip
    while i1 < amp.size - 1 and amp[i1 + 1] <= amp[i1]:
        i1 += 1
    return i0, i1


def _local_peaks(f_hz: np.ndarray, amp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    i = np.flatnonzero((amp[1:-1] >= amp[:-2]) & (amp[1:-1] > amp[2:])) + 1
    return f_hz[i], amp[i]


def tune_dva(
    M,
    C,
    K,
    connection,
    mass_kg: float,
    *,
    target: int | ModalTarget,
    driving_point,
    modes: ModalResult | None = None,
    method: str = "full",
    band_rel: float = 0.35,
    check_band_rel: float = 1.0,
    n_freq: int = 300,
    solver: str = "auto",
) -> DvaTuning:
    """Tune a DVA of given mass on one mode of a linear system and measure its effect.

    Parameters
    ----------
    M, C, K : ndarray, shape (n, n)
        Primary system [kg], [N s/m], [N/m] (e.g. ``LinearSystem.M`` ...).
    connection : int or ndarray, shape (n,)
        Where the absorber is attached: DOF index or interpolation vector.
    mass_kg : float
        Absorber mass [kg].
    target : int or ModalTarget
        Index of the target mode in ``modes`` (or in ``damped_modes(M, C, K)``), or the
        target's modal values at ``connection`` (then no eigen-solution of the primary is
        needed).
    driving_point : int or ndarray, shape (n,)
        Excitation/response point of the receptance used to judge (and, for ``"full"``,
        to tune) the absorber: DOF index or load/observation vector ``b`` (``H = b^T Z^-1 b``).
    modes : ModalResult, optional
        Precomputed primary modes (saves one eigen-solution; unused with a ModalTarget).
        Without them an index target needs every mode: ``damped_modes`` without a frequency
        limit, i.e. its dense path (``solver="sparse"`` then raises; pass ``modes``).
    method : {"den_hartog", "modal", "full"}
        Tuning rule (see module docstring).
    band_rel : float
        Widest band searched: ``[f_n / (1 + band_rel), f_n (1 + band_rel)]`` [-]; the band
        actually used is the target's lobe within it (see ``DvaTuning.band_hz``).
    check_band_rel : float
        Band where the absorber's side effects are measured and penalized:
        ``[f_n / (1 + check_band_rel), f_n (1 + check_band_rel)]`` [-], ``>= band_rel``. The
        objective is the lobe's peak plus the largest rise of the receptance anywhere else in
        this band, so that a detuned absorber cannot buy a lower lobe peak with a split peak
        just outside the lobe (default 1.0: an octave either side).
    n_freq : int
        Log-spaced frequencies in the widest band (``band_rel``) for the receptances; the
        check band gets the same density.
    solver : {"auto", "dense", "sparse"}
        Linear-algebra path of the receptances (:func:`vehicle_track.frf.receptance`) and of
        the eigen-solutions (:func:`vehicle_track.modal.damped_modes`); all give the same
        design to solver precision, ``"auto"`` goes sparse for large sparse systems.

    Returns
    -------
    DvaTuning
        ``.absorber`` is the tuned absorber (not placed: ``host`` None).
    """
    if method not in TUNING_METHODS:
        raise ValueError(f"method must be one of {TUNING_METHODS}, got {method!r}")
    if not (np.isfinite(mass_kg) and mass_kg > 0):
        raise ValueError(f"mass_kg must be > 0 [kg], got {mass_kg}")
    if not band_rel > 0:
        raise ValueError(f"band_rel must be > 0 [-], got {band_rel}")
    if not check_band_rel >= band_rel:
        raise ValueError(f"check_band_rel must be >= band_rel = {band_rel} [-], "
                         f"got {check_band_rel}")
    M, C, K = _mck(M, C, K)
    n = M.shape[0]
    s = connection_vector(connection, n)
    b = connection_vector(driving_point, n)
    if isinstance(target, ModalTarget):
        f_n = float(target.frequency_hz)
        zeta_n = float(target.damping_ratio)
        m_eff = float(target.effective_mass_kg)
        k_eff = (m_eff * (2.0 * np.pi * f_n) ** 2 if target.effective_stiffness_n_per_m is None
                 else float(target.effective_stiffness_n_per_m))
        target_index = int(target.index)
    else:
        if modes is None:
            modes = damped_modes(M, C, K, method=solver)
        if not 0 <= target < modes.n_modes:
            raise ValueError(f"target mode index {target} outside [0, {modes.n_modes})")
        m_eff, k_eff = effective_mass_stiffness(M, K, modes.shapes[:, target], s)
        if not np.isfinite(m_eff) or m_eff <= 0:
            raise ValueError(f"target mode {target} does not move the connection point")
        f_n = float(modes.frequency_hz[target])
        zeta_n = float(modes.damping_ratio[target])
        target_index = int(target)
    mu = mass_kg / m_eff

    wide = (f_n / (1.0 + band_rel), f_n * (1.0 + band_rel))
    check = (f_n / (1.0 + check_band_rel), f_n * (1.0 + check_band_rel))
    # the same log density in the check band as n_freq gives the search band
    n_check = max(int(n_freq), int(np.ceil(n_freq * np.log1p(check_band_rel) / np.log1p(band_rel))))
    f_all = np.geomspace(check[0], check[1], n_check)
    w_all = 2.0 * np.pi * f_all
    X = receptance(M, C, K, w_all, np.column_stack([b, s]), method=solver)  # [nf, n, 2]
    # the target's lobe of the driving-point FRF: between the valleys around the local
    # maximum nearest f_n, within the search band, so that neighbouring modes' peaks do not
    # set the objective
    Hb_all = X[:, :, 0] @ b
    amp0_all = np.abs(Hb_all)
    in_wide = np.flatnonzero((f_all >= wide[0] * (1 - 1e-12)) & (f_all <= wide[1] * (1 + 1e-12)))
    j0, j1 = _lobe(f_all[in_wide], amp0_all[in_wide], f_n)
    i0, i1 = int(in_wide[j0]), int(in_wide[j1])
    in_lobe = np.zeros(f_all.size, dtype=bool)
    in_lobe[i0 : i1 + 1] = True
    band = (float(f_all[i0]), float(f_all[i1]))
    H_sb = X[:, :, 0] @ s
    H_bs = X[:, :, 1] @ b
    H_ss = X[:, :, 1] @ s

    def h_with(absorber: Absorber):
        z = absorber.dynamic_stiffness(w_all)
        return Hb_all - H_bs * z * H_sb / (1.0 + z * H_ss)

    def tuned(phi, xi) -> Absorber:
        return Absorber.tuned(mass_kg, f_n, phi, xi)

    def objective(phi, xi):
        # lobe peak with the absorber, plus the worst increase it causes elsewhere in the
        # check band (so that a detuned absorber cannot "win" by moving a peak out of the lobe)
        a = np.abs(h_with(tuned(phi, xi)))
        rise = a[~in_lobe] - amp0_all[~in_lobe]
        return float(a[in_lobe].max()) + (max(float(rise.max()), 0.0) if rise.size else 0.0)

    phi, xi = den_hartog(mu)
    if method in ("modal", "full"):
        opt = optimize_two_dof(mu, min(max(zeta_n, 0.0), 0.99))
        phi, xi = opt.phi, opt.xi
    if method == "full":
        p2, x2, pk2 = _grid_then_local_minimax(objective, phi, xi)
        if pk2 < objective(phi, xi):  # never return worse than the starting point
            phi, xi = p2, x2
    absorber = tuned(phi, xi)
    amp1_all = np.abs(h_with(absorber))
    amp1 = amp1_all[in_lobe]
    peak0, peak1 = float(amp0_all[in_lobe].max()), float(amp1.max())
    rise = amp1_all[~in_lobe] - amp0_all[~in_lobe]
    outside_rise = max(float(rise.max()), 0.0) if rise.size else 0.0

    # split modes: the two modes of the augmented system with most absorber energy near f_n
    M2, C2, K2 = attach_absorber(M, C, K, s, absorber)
    md2 = damped_modes_near(M2, C2, K2, f_n, n_modes=min(24, 2 * (n + 1) - 2), method=solver)
    ga = [DofGroup("absorber", "", (n,)), DofGroup("primary", "", tuple(range(n)))]
    e_abs = np.array([energy_fractions(M2, md2.shapes[:, j], ga)[0] for j in range(md2.n_modes)])
    # the target splits near itself: its search band, not the wider check band (where the
    # coupled model's other modes with absorber energy lie)
    near = np.flatnonzero((md2.frequency_hz >= wide[0]) & (md2.frequency_hz <= wide[1]))
    pick = near[np.argsort(e_abs[near])[::-1][:2]] if near.size else np.array([], dtype=int)
    pick = np.sort(pick)
    split_f = tuple(float(md2.frequency_hz[j]) for j in pick) + (np.nan,) * (2 - pick.size)
    split_z = tuple(float(md2.damping_ratio[j]) for j in pick) + (np.nan,) * (2 - pick.size)
    pf, pa = _local_peaks(f_all, amp1_all)
    split_db = []
    for fs in split_f:
        if not np.isfinite(fs) or pf.size == 0:
            split_db.append(float("nan"))
            continue
        j = int(np.argmin(np.abs(np.log(pf / fs))))
        ok = abs(np.log(pf[j] / fs)) < 0.25
        split_db.append(float(20 * np.log10(pa[j] / peak0)) if ok else float("nan"))

    return DvaTuning(
        absorber=absorber,
        method=method,
        target_index=target_index,
        target_frequency_hz=f_n,
        target_damping_ratio=zeta_n,
        effective_mass_kg=float(m_eff),
        effective_stiffness_n_per_m=float(k_eff),
        band_hz=(float(band[0]), float(band[1])),
        peak_without_m_per_n=peak0,
        peak_with_m_per_n=peak1,
        peak_reduction_db=float(20 * np.log10(peak0 / peak1)),
        split_frequency_hz=(split_f[0], split_f[1]),
        split_damping_ratio=(split_z[0], split_z[1]),
        split_peak_db=(split_db[0], split_db[1]),
        outside_increase_db=float(20 * np.log10(1.0 + outside_rise / peak0)),
        check_band_hz=(float(f_all[0]), float(f_all[-1])),
        net_peak_change_db=float(20 * np.log10(amp1_all.max() / amp0_all.max())),
    )
