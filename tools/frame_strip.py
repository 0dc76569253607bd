"""Frames of a video side by side in one png (the README's 4-frame pictures).

    python tools/frame_strip.py docs/results/pull_door_policy.mp4 --times 1.0 2.5 4.0 7.5 --out strip.png

Each frame is taken at the first video frame at or after its time, scaled to `--width` pixels wide.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np


def frame_strip(video: str, times_s: list[float], width: int = 320) -> np.ndarray:
    """(H, width * len(times_s), 3) uint8 image of the frames at `times_s` seconds."""
    import imageio.v2 as imageio
    from PIL import Image

    reader = imageio.get_reader(video)
    fps = float(reader.get_meta_data()["fps"])
    frames = [frame for frame in reader]
    reader.close()
    duration = len(frames) / fps
    picked = []
    for t in times_s:
        index = int(np.ceil(t * fps - 1e-9))
        if not 0 <= index < len(frames):
            raise ValueError(f"time {t} s lies outside the video ({duration:.2f} s, {len(frames)} frames)")
        image = Image.fromarray(frames[index])
        height = round(image.height * width / image.width)
        picked.append(np.asarray(image.resize((width, height), Image.LANCZOS)))
    return np.concatenate(picked, axis=1)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python tools/frame_strip.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("video")
    parser.add_argument("--times", type=float, nargs="+", required=True, help="seconds into the video")
    parser.add_argument("--width", type=int, default=320, help="width of each frame in the strip, pixels")
    parser.add_argument("--out", required=True, help="png to write")
    args = parser.parse_args(argv)
    if args.width < 8:
        print(f"error: --width must be >= 8 pixels, got {args.width}", file=sys.stderr)
        return 2
    try:
        strip = frame_strip(args.video, args.times, args.width)
    except (ValueError, FileNotFoundError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    from curiosity_rl.figures import save_array

    save_array(strip, args.out)
    print(f"written: {args.out} ({strip.shape[1]} x {strip.shape[0]})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
