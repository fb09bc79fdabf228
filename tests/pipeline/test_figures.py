"""Figure functions: PNG written, readable (non-blank), data-dependent, no pyplot import."""

import subprocess
import sys

import numpy as np
import pytest

from pipeline import figures

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _png_ok(path):
    from matplotlib import image

    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    w = int.from_bytes(data[16:20], "big")
    h = int.from_bytes(data[20:24], "big")
    assert w >= 600 and h >= 400
    img = image.imread(path)
    assert img[..., :3].std() > 0.02  # not a blank canvas
    return img


def test_all_figures(tmp_path):
    t = np.linspace(0, 2, 500)
    p = figures.time_histories(
        tmp_path / "a" / "th.png",
        {"no DVA": (t, np.sin(9 * t)), "DVA 100 kg": (t, 0.5 * np.sin(9 * t))},
        ylabel="Velocity [mm/s]", title="2 m",
    )
    assert p == tmp_path / "a" / "th.png"
    _png_ok(p)
    f = np.geomspace(2, 100, 30)
    amp = np.exp(-((np.log(f)[:, None] - np.log(20)) ** 2)) * np.exp(-((t[None, :] - 1) ** 2))
    _png_ok(figures.scalogram_map(tmp_path / "sc.png", t, f, amp,
                                  colorbar_label="Velocity amplitude [mm/s]",
                                  peaks=[(1.0, 20.0)], coi_mask=amp > 0.01))
    h = 1 / (1 - (f / 30) ** 2 + 0.1j * f / 30)
    _png_ok(figures.frf_magnitudes(tmp_path / "frf.png", f, {"without": h, "with": h / 2},
                                   ylabel="Receptance [m/N]"))
    labels = ["1", "1.25", "1.6", "2"]
    for style in ("step", "bar"):
        _png_ok(figures.third_octave_spectra(
            tmp_path / f"to_{style}.png", labels,
            {"ref": np.array([60, 62, -np.inf, 70.0]), "DVA": np.array([58, 60, 61, 65.0])},
            style=style))
    d = np.array([2, 4, 8, 16.0])
    _png_ok(figures.rms_versus_distance(tmp_path / "rms.png", d, {"ref": 1 / d, "DVA": 0.7 / d}))
    _png_ok(figures.ratio_versus_distance(tmp_path / "ratio.png", d, {"DVA": 0.7 + 0 * d}))


def test_long_scalogram_columns_keep_every_peak(tmp_path):
    # 40 000 samples are drawn as at most MAP_COLUMNS max-pooled columns: a peak one sample
    # wide keeps its level, its time within one block, and the cone of influence stays
    # conservative (a block is inside only if all its samples are)
    t = np.linspace(0.0, 4.0, 40_000)
    f = np.geomspace(2, 100, 20)
    amp = np.random.default_rng(3).random((f.size, t.size)) * 0.1
    amp[10, 31_017] = 1.0
    inside = np.ones_like(amp, bool)
    inside[:, :5] = False
    tp, ap, mp = figures.pooled_columns(t, amp, inside)
    assert tp.size <= figures.MAP_COLUMNS and ap.shape == (f.size, tp.size)
    assert np.allclose(ap.max(axis=1), amp.max(axis=1))
    j = int(np.argmax(ap[10]))
    assert abs(tp[j] - t[31_017]) <= 4.0 / figures.MAP_COLUMNS
    assert not mp[:, 0].any() and mp[:, 1:].all()
    assert np.all(np.diff(tp) > 0)
    # short records are drawn as they are
    short = figures.pooled_columns(t[:100], amp[:, :100], None)
    assert short[0] is not None and short[0].size == 100 and short[2] is None
    _png_ok(figures.scalogram_map(tmp_path / "long.png", t, f, amp, colorbar_label="a [-]",
                                  coi_mask=inside))


def test_image_depends_on_data(tmp_path):
    d = np.array([2, 4, 8.0])
    a = _png_ok(figures.rms_versus_distance(tmp_path / "a.png", d, {"x": 1 / d}))
    b = _png_ok(figures.rms_versus_distance(tmp_path / "b.png", d, {"x": 1 / d**3}))
    assert a.shape == b.shape and np.abs(a - b).max() > 0.1


def test_bad_inputs(tmp_path):
    with pytest.raises(ValueError, match="shape"):
        figures.rms_versus_distance(tmp_path / "x.png", np.arange(3.0), {"a": np.arange(4.0)})
    with pytest.raises(ValueError, match="png"):
        figures.ratio_versus_distance(tmp_path / "x.pdf", np.arange(3.0), {"a": np.ones(3)})
    with pytest.raises(ValueError, match="mapping"):
        figures.time_histories(tmp_path / "x.png", {}, ylabel="v")
    with pytest.raises(ValueError, match="amplitude shape"):
        figures.scalogram_map(tmp_path / "x.png", np.arange(3.0), np.arange(1.0, 3.0),
                              np.zeros((3, 3)), colorbar_label="a")
    with pytest.raises(ValueError, match="style"):
        figures.third_octave_spectra(tmp_path / "x.png", ["1"], {"a": np.ones(1)}, style="pie")


def test_import_has_no_side_effects(tmp_path):
    # importing the module loads no matplotlib at all; drawing uses the Agg canvas directly
    # and never pyplot (so no global backend or figure state is touched)
    code = (
        "import sys, numpy as np; import pipeline.figures as F; "
        "assert 'matplotlib' not in sys.modules; "
        f"F.rms_versus_distance({str(tmp_path / 'x.png')!r}, np.ones(2), {{'a': np.ones(2)}}); "
        "assert 'matplotlib.pyplot' not in sys.modules; print('ok')"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "x.png").is_file()
