"""A lossless, column-wise archive of a metrics.csv: half the size of the same file xz-compressed as text.

Most metrics are float32 values written as Python floats (`repr`, up to 17 digits): as text, xz cannot
compress the digits of the mantissa much. Stored as the float32 they came from, each column's bytes
shuffled so that like bytes sit together, then xz-compressed, the same table takes about half the room
(a 4000-row, 41-column run: 0.91 MB as .csv.xz, 0.46 MB here). Decoding gives back the CSV text byte for
byte: `encode` checks that before it returns, and refuses (CodecError) a table it cannot keep exactly, which
the caller then keeps as compressed text.

Column kinds, chosen per column from its cells (empty cells, of columns that appear mid-run, are kept as a
mask): `int` (delta-coded int64), `f4` (float32 whose repr is the cell), `f8` (float64 likewise), `text`.

File: an xz stream of one JSON line (format, columns, kinds, rows, line terminator, byte sizes of the
parts) followed by each column's parts (its empty-cell mask where it has empty cells, then its values).

A fork or extension of a run starts with its parent's rows. `encode(text, base=(reference, base_text))`
stores only the rows after those it shares with the start of `base_text` (format 2): the JSON line then
names the base (`reference`, e.g. a relative path), how many rows come from it and the SHA-256 of those
rows as CSV text, and `decode` needs a `read_base` that gives the base's text back; a base whose first rows
changed is refused, not silently mixed in.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import lzma
from collections.abc import Callable

import numpy as np

FORMAT = 1  # a table stored whole
FORMAT_SHARED = 2  # a table whose first rows are another archive's (see encode's base)
PRESET = 9 | lzma.PRESET_EXTREME


class CodecError(ValueError):
    """A metrics table this codec cannot store exactly (the caller keeps it as compressed text)."""


def _shuffled(values: np.ndarray) -> bytes:
    """The array's bytes, byte 0 of every value first, then byte 1, ... (like bytes compress together)."""
    return np.ascontiguousarray(values.view(np.uint8).reshape(-1, values.itemsize).T).tobytes()


def _unshuffled(blob: bytes, dtype: str, count: int) -> np.ndarray:
    size = np.dtype(dtype).itemsize
    return np.frombuffer(blob, np.uint8).reshape(size, count).T.copy().view(dtype).reshape(count)


def _as_int(cells: list[str]) -> np.ndarray | None:
    try:
        values = [int(c) for c in cells]
    except ValueError:
        return None
    if any(str(v) != c for v, c in zip(values, cells)) or any(abs(v) >= 2**62 for v in values):
        return None
    return np.array(values, np.int64)


def _as_float(cells: list[str], dtype) -> np.ndarray | None:
    try:
        values = np.array([float(c) for c in cells], np.float64)
    except ValueError:
        return None
    narrowed = values.astype(dtype)
    if any(repr(float(v)) != c for v, c in zip(narrowed, cells)):
        return None
    return narrowed


def _encode_column(cells: list[str]) -> tuple[str, list[bytes]]:
    """(kind, parts) of one column: [mask] + [values]."""
    empty = np.array([c == "" for c in cells], np.uint8)
    present = [c for c in cells if c != ""]
    parts = [empty.tobytes()] if empty.any() else []
    if not present:
        return "empty", parts
    ints = _as_int(present)
    if ints is not None:
        return ("int", parts + [_shuffled(np.diff(ints, prepend=np.int64(0)))])
    for kind, dtype in (("f4", np.float32), ("f8", np.float64)):
        floats = _as_float(present, dtype)
        if floats is not None:
            return kind, parts + [_shuffled(floats)]
    if any("\n" in c for c in present):
        raise CodecError("a text cell holds a line break")
    return "text", parts + ["\n".join(present).encode("utf-8")]


def _decode_column(kind: str, parts: list[bytes], rows: int) -> list[str]:
    masked = len(parts) == (1 if kind == "empty" else 2)
    empty = np.frombuffer(parts[0], np.uint8).astype(bool) if masked else np.zeros(rows, bool)
    count = int((~empty).sum())
    if kind == "empty":
        present: list[str] = []
    elif kind == "int":
        present = [str(v) for v in np.cumsum(_unshuffled(parts[-1], "int64", count)).tolist()]
    elif kind in ("f4", "f8"):
        values = _unshuffled(parts[-1], "float32" if kind == "f4" else "float64", count)
        present = [repr(v) for v in values.astype(np.float64).tolist()]
    elif kind == "text":
        present = parts[-1].decode("utf-8").split("\n") if count else []
    else:
        raise CodecError(f"unknown column kind {kind!r}")
    cells, it = [""] * rows, iter(present)
    for row in np.flatnonzero(~empty):
        cells[row] = next(it)
    return cells


def _csv_text(header: list[str], columns: list[list[str]], rows: int, terminator: str) -> str:
    out = io.StringIO(newline="")
    writer = csv.writer(out, lineterminator=terminator)
    writer.writerow(header)
    writer.writerows(zip(*columns) if columns else [[]] * rows)
    return out.getvalue()


def _parse(text: str) -> tuple[list[str], list[list[str]], str]:
    """(header, rows, line terminator) of a CSV text; CodecError for a table the columns cannot keep."""
    terminator = "\r\n" if "\r\n" in text else "\n"
    table = list(csv.reader(io.StringIO(text, newline="")))
    if not table:
        raise CodecError("no header")
    header, body = table[0], table[1:]
    if any(len(r) != len(header) for r in body):
        raise CodecError("rows of different widths")
    return header, body, terminator


def _digest(header: list[str], rows: list[list[str]], terminator: str) -> str:
    return hashlib.sha256(_csv_text(header, [list(c) for c in zip(*rows)], len(rows), terminator).encode()).hexdigest()


def shared_rows(text: str, base_text: str) -> int:
    """How many leading rows `text` shares with `base_text` (0 where their headers or line ends differ)."""
    header, body, terminator = _parse(text)
    base_header, base_body, base_terminator = _parse(base_text)
    if header != base_header or terminator != base_terminator:
        return 0
    return common_prefix(body, base_body)


def common_prefix(rows: list[list[str]], other: list[list[str]]) -> int:
    """How many leading rows two row lists have in common."""
    count = 0
    for row, other_row in zip(rows, other):
        if row != other_row:
            break
        count += 1
    return count


def encode(text: str, base: tuple[str, str] | None = None) -> bytes:
    """The archive of a CSV text (header and rows); CodecError where decoding would not give it back.

    base: (reference, base_text): keep only the rows after the leading rows `text` shares with base_text
    (CodecError if it shares none); decoding then reads the base through `reference`."""
    header, body, terminator = _parse(text)
    meta = {"format": FORMAT}
    if base is not None:
        reference, base_text = base
        count = shared_rows(text, base_text)
        if count == 0:
            raise CodecError(f"the table shares no leading rows with its base {reference!r}")
        meta = {"format": FORMAT_SHARED,
                "base": {"reference": reference, "rows": count, "sha256": _digest(header, body[:count], terminator)}}
        body = body[count:]
    kinds, parts, sizes = [], [], []
    for cells in (list(col) for col in zip(*body)) if body else ([] for _ in header):
        kind, column_parts = _encode_column(cells)
        kinds.append(kind)
        parts += column_parts
        sizes.append([len(p) for p in column_parts])
    meta |= {"columns": header, "kinds": kinds, "rows": len(body), "eol": terminator, "sizes": sizes}
    blob = lzma.compress(json.dumps(meta).encode("utf-8") + b"\n" + b"".join(parts), preset=PRESET)
    if decode(blob, (lambda _: base[1]) if base is not None else None) != text:
        raise CodecError("the decoded table differs from the CSV text")
    return blob


def _meta(raw: bytes) -> tuple[dict, int]:
    line_end = raw.index(b"\n")
    meta = json.loads(raw[:line_end])
    if meta.get("format") not in (FORMAT, FORMAT_SHARED):
        raise CodecError(f"metrics archive format {meta.get('format')!r}, this code reads {FORMAT} and {FORMAT_SHARED}")
    return meta, line_end + 1


def base_reference(blob: bytes) -> str | None:
    """The reference of the archive whose rows this one starts with; None for a table stored whole."""
    meta, _ = _meta(lzma.decompress(blob))
    return meta["base"]["reference"] if "base" in meta else None


def decode(blob: bytes, read_base: Callable[[str], str] | None = None) -> str:
    """The CSV text an archive was made from; `read_base(reference)` gives a shared-rows archive's base text."""
    raw = lzma.decompress(blob)
    meta, offset = _meta(raw)
    columns = []
    for kind, sizes in zip(meta["kinds"], meta["sizes"]):
        parts = []
        for size in sizes:
            parts.append(raw[offset: offset + size])
            offset += size
        columns.append(_decode_column(kind, parts, meta["rows"]))
    rows = meta["rows"]
    if "base" in meta:
        base = meta["base"]
        if read_base is None:
            raise CodecError(f"this archive starts with {base['rows']} rows of {base['reference']!r}: "
                             "decode it with read_base")
        header, base_body, terminator = _parse(read_base(base["reference"]))
        shared = base_body[: base["rows"]]
        if (header != meta["columns"] or terminator != meta["eol"] or len(shared) < base["rows"]
                or _digest(header, shared, terminator) != base["sha256"]):
            raise CodecError(f"the base {base['reference']!r} no longer starts with the {base['rows']} rows "
                             "this archive shares with it")
        columns = [[row[i] for row in shared] + column for i, column in enumerate(columns)]
        rows += len(shared)
    return _csv_text(meta["columns"], columns, rows, meta["eol"])
