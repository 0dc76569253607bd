"""Check that every file path a doc names exists (python tools/doc_paths.py): README.md and docs/**/*.md.

A path is a `docs/...`, `experiments/...`, `resources/...`, `benchmarks/...` or `tools/...` token, or the
target of a relative Markdown link; the outputs a command is told to write (after --video, --out, --rerun,
--record, --run-dir) and files a doc says are not kept are not required. Exits 1 listing the missing ones.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TOKEN = re.compile(r"(?<![\w/.<-])((?:docs|experiments|resources|benchmarks|tools)/[\w./{},*<>-]*[\w/}])")
LINK = re.compile(r"\]\(([^)#\s]+)\)")
OUTPUT_FLAGS = ("--video", "--out", "--rerun", "--record", "--run-dir", "--csv", "--save", "--archive")


def _expand(token: str) -> list[str]:
    """'a/{b,c}/d' -> ['a/b/d', 'a/c/d']."""
    m = re.search(r"\{([^}]*)\}", token)
    if not m:
        return [token]
    return [x for part in m.group(1).split(",") for x in _expand(token[: m.start()] + part + token[m.end():])]


def missing_paths(doc: Path) -> list[tuple[int, str]]:
    """(line, path) of the paths `doc` names that do not exist."""
    text = doc.read_text()
    found = []
    # files a command in this doc writes (a video that a later command reads) need not be in the tree
    written = {m.group(1) for m in re.finditer(r"--(?:video|out|rerun|archive) (\S+?)[`\s]", text)}
    for m in TOKEN.finditer(text):
        before = text[max(0, m.start() - 12): m.start()].strip()
        after = text[m.end(): m.end() + 40]
        token = m.group(1).rstrip(".")
        if any(before.endswith(flag) for flag in OUTPUT_FLAGS) or "not kept in the tree" in after \
                or token in written or token.endswith("_"):
            continue
        if any(ch in token for ch in "*<>") or token.endswith("/"):
            token = token.rstrip("/")
            if any(ch in token for ch in "*<>"):
                continue
        for path in _expand(token):
            if not (ROOT / path).exists():
                found.append((text.count("\n", 0, m.start()) + 1, path))
    for m in LINK.finditer(text):
        target = m.group(1)
        if "://" in target or target.startswith("mailto:"):
            continue
        if not (doc.parent / target).exists():
            found.append((text.count("\n", 0, m.start()) + 1, target))
    return found


def main() -> int:
    docs = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
    bad = [(doc, line, path) for doc in docs for line, path in missing_paths(doc)]
    for doc, line, path in bad:
        print(f"{doc.relative_to(ROOT)}:{line}: {path} does not exist")
    print(f"{len(docs)} docs checked, {len(bad)} missing paths")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
