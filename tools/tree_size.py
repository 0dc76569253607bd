"""The tracked working tree's size against its budget (python tools/tree_size.py --budget-mib 60).

Sums the bytes of every file git tracks (as `git ls-files -z | xargs -0 du -cb` does), prints the total and
the largest folders, and exits 1 above the budget: .ci/run runs it, so the tree stays small.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from collections import Counter
from pathlib import Path

MIB = 1024 * 1024


def tracked_sizes(repo: Path) -> dict[str, int]:
    """{path: bytes} of the files git tracks in `repo` that exist in its working tree."""
    out = subprocess.run(["git", "-C", str(repo), "ls-files", "-z"], capture_output=True, check=True).stdout
    sizes = {}
    for name in out.decode().split("\0"):
        path = repo / name
        if name and path.is_file() and not path.is_symlink():
            sizes[name] = path.stat().st_size
    return sizes


def largest_folders(sizes: dict[str, int], depth: int = 3, count: int = 5) -> list[tuple[str, int]]:
    folders = Counter()
    for name, size in sizes.items():
        folders["/".join(name.split("/")[:-1][:depth]) or "."] += size
    return folders.most_common(count)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--budget-mib", type=float, default=60.0, help="the tree's budget in MiB (default 60)")
    parser.add_argument("--repo", type=Path, default=Path(__file__).resolve().parent.parent)
    args = parser.parse_args(argv)
    if not args.budget_mib > 0:
        parser.error(f"--budget-mib must be > 0, got {args.budget_mib}")
    sizes = tracked_sizes(args.repo)
    total = sum(sizes.values())
    print(f"tracked tree: {total / MIB:.2f} MiB in {len(sizes)} files, budget {args.budget_mib:g} MiB")
    for folder, size in largest_folders(sizes):
        print(f"  {size / MIB:7.2f} MiB  {folder}/")
    if total > args.budget_mib * MIB:
        print(f"error: the tracked tree is {total / MIB - args.budget_mib:.2f} MiB over its budget: compress or "
              f"drop archived results (docs/results/README.md says what is kept)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
