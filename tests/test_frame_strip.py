"""tools/frame_strip.py: the README's frame strips are cut at the asked times."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_SPEC = importlib.util.spec_from_file_location("frame_strip", Path(__file__).parents[1] / "tools" / "frame_strip.py")
frame_strip = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(frame_strip)


@pytest.fixture
def video(tmp_path):
    import imageio.v2 as imageio

    path = tmp_path / "grey.mp4"
    writer = imageio.get_writer(str(path), fps=10, macro_block_size=1)
    for i in range(20):  # frame i is uniformly grey at 12 * i
        writer.append_data(np.full((48, 64, 3), 12 * i, dtype=np.uint8))
    writer.close()
    return path


def test_frames_at_the_given_times_side_by_side(video):
    strip = frame_strip.frame_strip(str(video), [0.0, 0.5, 1.9], width=32)
    assert strip.shape == (24, 96, 3)
    levels = [strip[:, 32 * k: 32 * (k + 1)].mean() for k in range(3)]
    assert levels == pytest.approx([0, 60, 228], abs=4)  # frames 0, 5, 19 (lossy codec)


def test_time_outside_the_video_is_an_error(video, tmp_path, capsys):
    assert frame_strip.main([str(video), "--times", "2.5", "--out", str(tmp_path / "s.png")]) == 2
    assert "outside the video (2.00 s, 20 frames)" in capsys.readouterr().err
