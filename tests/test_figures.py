"""Palette PNGs (curiosity_rl/figures.py): smaller, and the same picture to the eye."""

import numpy as np
from PIL import Image

from curiosity_rl import figures


def _figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4, 3))
    x = np.linspace(0, 10, 500)
    ax.plot(x, np.sin(x), label="sin")
    ax.imshow(np.outer(np.linspace(0, 1, 50), np.linspace(0, 1, 50)), extent=(0, 10, -1, 1), aspect="auto")
    ax.legend()
    return fig


def test_a_figure_is_written_as_a_palette_png_close_to_the_rgba_one(tmp_path):
    import matplotlib.pyplot as plt

    fig = _figure()
    fig.savefig(tmp_path / "rgba.png", dpi=100)
    path = figures.save_figure(fig, tmp_path / "palette.png", dpi=100)
    assert not plt.fignum_exists(fig.number)  # closed
    palette, rgba = Image.open(path), Image.open(tmp_path / "rgba.png")
    assert palette.mode == "P" and palette.size == rgba.size
    diff = np.abs(np.asarray(palette.convert("RGB"), np.int16) - np.asarray(rgba.convert("RGB"), np.int16))
    assert np.percentile(diff, 99) <= 12 and diff.mean() < 2.0
    assert path.stat().st_size < (tmp_path / "rgba.png").stat().st_size


def test_compact_png_rewrites_in_place_once_and_arrays_are_saved(tmp_path):
    rng = np.random.default_rng(0)
    pixels = np.repeat(np.repeat(rng.integers(0, 255, (12, 16, 3), dtype=np.uint8), 8, 0), 8, 1)
    Image.fromarray(pixels).save(tmp_path / "frames.png")
    before, after = figures.compact_png(tmp_path / "frames.png")
    assert after < before and Image.open(tmp_path / "frames.png").mode == "P"
    assert figures.compact_png(tmp_path / "frames.png") == (after, after)  # already a palette PNG
    # 192 colours fit the palette exactly
    assert (np.asarray(Image.open(tmp_path / "frames.png").convert("RGB")) == pixels).all()
    saved = figures.save_array(pixels, tmp_path / "strip.png")
    assert (np.asarray(Image.open(saved).convert("RGB")) == pixels).all()
