"""PNG output shared by every figure the package writes: 256-colour palette PNGs.

Matplotlib's RGBA PNGs of these plots and MuJoCo frame strips are about three times larger than the same
picture with a 256-colour palette, with no visible difference (median-cut palette, no dithering); the docs
and the grid's archive keep many of them under the tracked tree's size budget (tools/tree_size.py).
"""

from __future__ import annotations

from io import BytesIO
from pathlib import Path

PALETTE_COLOURS = 256


def palette_image(image):
    """A PIL image as a palette image of at most 256 colours."""
    from PIL import Image

    return image.convert("RGB").quantize(colors=PALETTE_COLOURS, method=Image.Quantize.MEDIANCUT)


def save_figure(fig, path: str | Path, dpi: int) -> Path:
    """Write a matplotlib figure as a palette PNG and close it."""
    import matplotlib.pyplot as plt
    from PIL import Image

    buffer = BytesIO()
    fig.savefig(buffer, dpi=dpi, format="png")
    plt.close(fig)
    buffer.seek(0)
    path = Path(path)
    palette_image(Image.open(buffer)).save(path, optimize=True)
    return path


def save_array(pixels, path: str | Path) -> Path:
    """Write an (H, W, 3) uint8 array (rendered frames) as a palette PNG."""
    from PIL import Image

    path = Path(path)
    palette_image(Image.fromarray(pixels)).save(path, optimize=True)
    return path


def compact_png(path: str | Path) -> tuple[int, int]:
    """Rewrite a PNG file in place as a palette PNG, if that is smaller; returns (bytes before, after)."""
    from PIL import Image

    path = Path(path)
    before = path.stat().st_size
    with Image.open(path) as image:
        if image.mode == "P":
            return before, before
        buffer = BytesIO()
        palette_image(image).save(buffer, format="png", optimize=True)
    if buffer.tell() < before:
        path.write_bytes(buffer.getvalue())
    return before, path.stat().st_size
