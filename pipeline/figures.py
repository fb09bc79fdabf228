"""Figures for the post-processing report: arrays in, a PNG file out.

Every function draws on a fresh :class:`matplotlib.figure.Figure` rendered by the Agg canvas
(no pyplot, no global backend switch, nothing happens at import), writes ``path`` (parent
folders created) and returns it as a :class:`pathlib.Path`. Axis labels carry units.

Curves are passed as mappings ``label -> array`` (one entry per scenario or receiver), in the
order they should appear in the legend.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

__all__ = [
    "time_histories",
    "scalogram_map",
    "frf_magnitudes",
    "third_octave_spectra",
    "rms_versus_distance",
    "ratio_versus_distance",
    "time_history_panels",
    "third_octave_panels",
]

_DPI = 120
_SIZE = (7.0, 4.2)


def _figure(size=_SIZE):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=_DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path) -> Path:
    p = Path(path)
    if p.suffix.lower() != ".png":
        raise ValueError(f"path={str(path)!r}: figures are written as .png")
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=_DPI)
    return p


def _check_curves(curves: Mapping[str, object], name: str) -> None:
    if not isinstance(curves, Mapping) or len(curves) == 0:
        raise ValueError(f"{name}: need a non-empty mapping label -> data")


def _finish(ax, *, title, legend=True, loc="best"):
    if title:
        ax.set_title(title)
    ax.grid(True, which="major", alpha=0.4)
    if ax.get_yscale() == "log" or ax.get_xscale() == "log":
        ax.grid(True, which="minor", alpha=0.15)
    if legend and ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize="small", loc=loc)


def time_histories(
    path,
    curves: Mapping[str, tuple[np.ndarray, np.ndarray]],
    *,
    ylabel: str,
    xlabel: str = "Time [s]",
    title: str | None = None,
    xlim_s: tuple[float, float] | None = None,
) -> Path:
    """Several time histories on one axis.

    Parameters
    ----------
    path : str or Path
        Output PNG.
    curves : mapping label -> (t [s], y)
        One curve per entry; ``t`` and ``y`` 1-D of equal length.
    ylabel : str, keyword-only
        Quantity and unit, e.g. ``"Velocity [mm/s]"``.
    xlim_s : (float, float) or None, keyword-only
        Time window shown [s].
    """
    _check_curves(curves, "curves")
    fig = _figure()
    ax = fig.add_subplot()
    for label, (t, y) in curves.items():
        t, y = np.asarray(t, float), np.asarray(y, float)
        if t.shape != y.shape or t.ndim != 1:
            raise ValueError(f"curve {label!r}: t and y must be 1-D of equal length")
        ax.plot(t, y, lw=0.9, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if xlim_s is not None:
        ax.set_xlim(*xlim_s)
    _finish(ax, title=title, legend=len(curves) > 1, loc="upper right")
    return _save(fig, path)


#: Most time columns a scalogram map draws (blocks of samples beyond it are max-pooled).
MAP_COLUMNS = 2000


def pooled_columns(times_s: np.ndarray, amplitude: np.ndarray, inside: np.ndarray | None = None,
                   n_columns: int = MAP_COLUMNS):
    """Time columns of a map reduced to at most ``n_columns`` blocks of consecutive samples.

    A figure shows about a thousand columns: drawing the largest amplitude of each block keeps
    every peak's level (tens of thousands of quads would cost seconds per map). Arrays in,
    arrays out; records with at most ``n_columns`` samples are returned unchanged.

    Parameters
    ----------
    times_s : ndarray, shape (n_time,)
        Times [s].
    amplitude : ndarray, shape (n_freq, n_time)
    inside : ndarray of bool, shape (n_freq, n_time), optional
        Cone of influence; a block is inside only when all its samples are.
    n_columns : int

    Returns
    -------
    times_s, amplitude, inside
        Block mean times [s], block maxima, block "all inside" (or None).
    """
    if times_s.size <= n_columns:
        return times_s, amplitude, inside
    start = np.arange(0, times_s.size, int(np.ceil(times_s.size / n_columns)))
    t = np.add.reduceat(times_s, start) / np.diff(np.append(start, times_s.size))
    a = np.maximum.reduceat(amplitude, start, axis=1)
    m = None if inside is None else np.logical_and.reduceat(inside, start, axis=1)
    return t, a, m


def scalogram_map(
    path,
    times_s: np.ndarray,
    frequencies_hz: np.ndarray,
    amplitude: np.ndarray,
    *,
    colorbar_label: str,
    title: str | None = None,
    log_frequency: bool = True,
    peaks: Sequence[tuple[float, float]] | None = None,
    coi_mask: np.ndarray | None = None,
) -> Path:
    """Time-frequency amplitude map (wavelet scalogram).

    Parameters
    ----------
    times_s : ndarray, shape (n_time,)
        Times [s].
    frequencies_hz : ndarray, shape (n_freq,)
        Analysis frequencies [Hz].
    amplitude : ndarray, shape (n_freq, n_time)
        Amplitude, e.g. ``Scalogram.amplitude`` [unit in ``colorbar_label``].
    colorbar_label : str, keyword-only
        Quantity and unit of the colour scale, e.g. ``"Velocity amplitude [mm/s]"``.
    log_frequency : bool, keyword-only
        Logarithmic frequency axis.
    peaks : sequence of (t [s], f [Hz]) or None, keyword-only
        Markers, e.g. the dominant frequency of each impact.
    coi_mask : ndarray of bool, shape (n_freq, n_time) or None, keyword-only
        Cone of influence: outside it the map is shaded.
    """
    t = np.asarray(times_s, float)
    f = np.asarray(frequencies_hz, float)
    a = np.asarray(amplitude, float)
    if a.shape != (f.size, t.size):
        raise ValueError(f"amplitude shape {a.shape} != (n_freq, n_time) = {(f.size, t.size)}")
    m = None
    if coi_mask is not None:
        m = np.asarray(coi_mask, bool)
        if m.shape != a.shape:
            raise ValueError("coi_mask must have the shape of amplitude")
    t, a, m = pooled_columns(t, a, m)
    fig = _figure()
    ax = fig.add_subplot()
    mesh = ax.pcolormesh(t, f, a, shading="nearest", cmap="viridis", rasterized=True)
    cb = fig.colorbar(mesh, ax=ax)
    cb.set_label(colorbar_label)
    if m is not None:
        shade = np.where(m, np.nan, 1.0)
        ax.pcolormesh(t, f, shade, shading="nearest", cmap="Greys", alpha=0.35, vmin=0, vmax=1,
                      rasterized=True)
    if peaks:
        pk = np.asarray(peaks, float).reshape(-1, 2)
        ax.plot(pk[:, 0], pk[:, 1], "w+", ms=10, mew=1.5, label="dominant frequency")
    if log_frequency:
        ax.set_yscale("log")
    ax.set_xlabel("Time [s]")
    ax.set_ylabel("Frequency [Hz]")
    _finish(ax, title=title, legend=bool(peaks), loc="upper right")
    return _save(fig, path)


def frf_magnitudes(
    path,
    frequency_hz: np.ndarray,
    curves: Mapping[str, np.ndarray],
    *,
    ylabel: str,
    title: str | None = None,
    log_x: bool = True,
    log_y: bool = True,
) -> Path:
    """Magnitudes of frequency response functions (e.g. with and without DVA).

    Parameters
    ----------
    frequency_hz : ndarray, shape (n,)
        Frequencies [Hz].
    curves : mapping label -> ndarray, shape (n,)
        Complex or real FRFs; ``|H|`` is plotted.
    ylabel : str, keyword-only
        Quantity and unit, e.g. ``"Receptance |x/F| [m/N]"``.
    """
    _check_curves(curves, "curves")
    f = np.asarray(frequency_hz, float)
    fig = _figure()
    ax = fig.add_subplot()
    for label, h in curves.items():
        h = np.abs(np.asarray(h))
        if h.shape != f.shape:
            raise ValueError(f"curve {label!r}: shape {h.shape} != frequency shape {f.shape}")
        ax.plot(f, h, lw=1.1, label=label)
    if log_x:
        ax.set_xscale("log")
    if log_y:
        ax.set_yscale("log")
    ax.set_xlabel("Frequency [Hz]")
    ax.set_ylabel(ylabel)
    _finish(ax, title=title, legend=len(curves) > 1)
    return _save(fig, path)


def third_octave_spectra(
    path,
    labels: Sequence[str],
    levels_db: Mapping[str, np.ndarray],
    *,
    ylabel: str = "Velocity level [dB re 1e-9 m/s]",
    title: str | None = None,
    style: str = "step",
) -> Path:
    """One-third-octave band spectra of several scenarios.

    Parameters
    ----------
    labels : sequence of str
        Nominal band mid-frequencies [Hz] ("1", "1.25", ...).
    levels_db : mapping scenario -> ndarray, shape (n_bands,)
        Band levels [dB]; -inf (empty band) is drawn as a gap.
    style : {"step", "bar"}, keyword-only
        Stairs per band, or grouped bars.
    """
    _check_curves(levels_db, "levels_db")
    if style not in ("step", "bar"):
        raise ValueError(f"style={style!r}: expected 'step' or 'bar'")
    nb = len(labels)
    x = np.arange(nb)
    fig = _figure((7.5, 4.2))
    ax = fig.add_subplot()
    finite = np.concatenate([np.asarray(v, float)[np.isfinite(v)] for v in levels_db.values()])
    floor = float(finite.min()) - 10.0 if finite.size else 0.0
    n_sc = len(levels_db)
    for i, (label, lv) in enumerate(levels_db.items()):
        lv = np.asarray(lv, float)
        if lv.shape != (nb,):
            raise ValueError(f"levels {label!r}: shape {lv.shape} != ({nb},)")
        lv = np.where(np.isfinite(lv), lv, np.nan)
        if style == "step":
            ax.stairs(lv, np.arange(nb + 1) - 0.5, label=label, lw=1.4, baseline=None)
        else:
            w = 0.8 / n_sc
            ax.bar(x - 0.4 + w * (i + 0.5), lv - floor, width=w, bottom=floor, label=label)
    ax.set_xticks(x)
    ax.set_xticklabels(labels, rotation=60, fontsize="small")
    ax.set_xlim(-0.6, nb - 0.4)
    ax.set_xlabel("One-third-octave band centre [Hz]")
    ax.set_ylabel(ylabel)
    _finish(ax, title=title, legend=n_sc > 1)
    return _save(fig, path)


def _plain_log_labels(ax) -> None:
    """Plain numbers ("0.2", "0.5") on a log axis spanning less than two decades, where
    matplotlib would print "2 x 10^-1" or nothing at all."""
    from matplotlib.ticker import FuncFormatter

    lo, hi = ax.get_ylim()
    if lo > 0 and hi / lo < 100:
        fmt = FuncFormatter(lambda v, _: f"{v:g}")
        ax.yaxis.set_major_formatter(fmt)
        ax.yaxis.set_minor_formatter(fmt)
        ax.tick_params(axis="y", which="minor", labelsize="small")


def _versus_distance(path, distances_m, curves, *, ylabel, title, log_y, reference_line,
                     limits=None):
    _check_curves(curves, "curves")
    d = np.asarray(distances_m, float)
    fig = _figure()
    ax = fig.add_subplot()
    for label, y in curves.items():
        y = np.asarray(y, float)
        if y.shape != d.shape:
            raise ValueError(f"curve {label!r}: shape {y.shape} != distances shape {d.shape}")
        ax.plot(d, y, "o-", ms=4, lw=1.2, label=label)
    if reference_line is not None:
        ax.axhline(reference_line, color="k", lw=0.8, ls="--")
    styles = ("--", "-.", ":", (0, (5, 1)))
    for i, (label, value) in enumerate((limits or {}).items()):
        ax.axhline(float(value), color="firebrick", lw=1.1, ls=styles[i % len(styles)],
                   label=label)
    if log_y:
        ax.set_yscale("log")
        _plain_log_labels(ax)
    ax.set_xlabel("Distance from the track [m]")
    ax.set_ylabel(ylabel)
    _finish(ax, title=title, legend=len(curves) > 1 or bool(limits))
    return _save(fig, path)


def rms_versus_distance(
    path,
    distances_m: np.ndarray,
    curves: Mapping[str, np.ndarray],
    *,
    ylabel: str = "Weighted RMS velocity [mm/s]",
    title: str | None = None,
    log_y: bool = True,
    limits: Mapping[str, float] | None = None,
) -> Path:
    """A level (RMS, PPV, VdB...) versus distance from the track, one curve per scenario.

    Parameters
    ----------
    distances_m : ndarray, shape (n,)
        Receiver distances [m].
    curves : mapping scenario -> ndarray, shape (n,)
        Levels [unit in ``ylabel``].
    log_y : bool, keyword-only
        Logarithmic level axis (default; use False for levels already in dB).
    limits : mapping label -> float, optional, keyword-only
        Criterion lines drawn across the figure (e.g. ``{"DIN 4150-2 A_u": 0.15}``)
        [unit in ``ylabel``].
    """
    return _versus_distance(path, distances_m, curves, ylabel=ylabel, title=title, log_y=log_y,
                            reference_line=None, limits=limits)


def ratio_versus_distance(
    path,
    distances_m: np.ndarray,
    curves: Mapping[str, np.ndarray],
    *,
    ylabel: str = "Amplitude reduction ratio [-]",
    title: str | None = None,
) -> Path:
    """Ratio (mitigated / reference) versus distance; dashed line at 1 (no isolation).

    Parameters
    ----------
    distances_m : ndarray, shape (n,)
        Receiver distances [m].
    curves : mapping scenario -> ndarray, shape (n,)
        Ratios [-] (0 means 100 % isolation, 1 means none).
    """
    return _versus_distance(path, distances_m, curves, ylabel=ylabel, title=title, log_y=False,
                            reference_line=1.0)


def _panel_figure(n_panels: int):
    fig = _figure((7.5, 1.2 + 2.1 * n_panels))
    axes = fig.subplots(n_panels, 1, sharex=True, squeeze=False)[:, 0]
    return fig, axes


def time_history_panels(
    path,
    panels: Mapping[str, Mapping[str, tuple[np.ndarray, np.ndarray]]],
    *,
    ylabel: str,
    xlabel: str = "Time [s]",
    title: str | None = None,
) -> Path:
    """Stacked time-history panels sharing the time axis (e.g. measured and predicted
    velocity, one panel per receiver).

    Parameters
    ----------
    panels : mapping panel title -> (mapping label -> (t [s], y))
        One axis per entry, top to bottom; the curves of each as in :func:`time_histories`.
    ylabel : str, keyword-only
        Quantity and unit of every panel, e.g. ``"Velocity [mm/s]"``.
    """
    _check_curves(panels, "panels")
    fig, axes = _panel_figure(len(panels))
    for ax, (name, curves) in zip(axes, panels.items(), strict=True):
        _check_curves(curves, f"panel {name!r}")
        for label, (t, y) in curves.items():
            t, y = np.asarray(t, float), np.asarray(y, float)
            if t.shape != y.shape or t.ndim != 1:
                raise ValueError(f"curve {label!r}: t and y must be 1-D of equal length")
            ax.plot(t, y, lw=0.9, label=label)
        ax.set_ylabel(ylabel, fontsize="small")
        _finish(ax, title=name, legend=len(curves) > 1, loc="upper right")
    axes[-1].set_xlabel(xlabel)
    if title:
        fig.suptitle(title)
    return _save(fig, path)


def third_octave_panels(
    path,
    labels: Sequence[str],
    panels: Mapping[str, Mapping[str, np.ndarray]],
    *,
    ylabel: str = "Level [dB re 1e-9 m/s]",
    title: str | None = None,
) -> Path:
    """Stacked one-third-octave spectra (e.g. measured and predicted, one panel per receiver).

    Parameters
    ----------
    labels : sequence of str
        Nominal band centres [Hz].
    panels : mapping panel title -> (mapping label -> ndarray, shape (n_bands,))
        Band levels [dB]; -inf (empty band) is a gap.
    """
    _check_curves(panels, "panels")
    nb = len(labels)
    fig, axes = _panel_figure(len(panels))
    for ax, (name, curves) in zip(axes, panels.items(), strict=True):
        _check_curves(curves, f"panel {name!r}")
        for label, lv in curves.items():
            lv = np.asarray(lv, float)
            if lv.shape != (nb,):
                raise ValueError(f"levels {label!r}: shape {lv.shape} != ({nb},)")
            ax.stairs(np.where(np.isfinite(lv), lv, np.nan), np.arange(nb + 1) - 0.5,
                      label=label, lw=1.4, baseline=None)
        ax.set_ylabel(ylabel, fontsize="small")
        _finish(ax, title=name, legend=len(curves) > 1)
    axes[-1].set_xticks(np.arange(nb))
    axes[-1].set_xticklabels(labels, rotation=60, fontsize="small")
    axes[-1].set_xlim(-0.6, nb - 0.4)
    axes[-1].set_xlabel("One-third-octave band centre [Hz]")
    if title:
        fig.suptitle(title)
    return _save(fig, path)
