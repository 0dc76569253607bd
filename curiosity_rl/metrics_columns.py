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
"""

from __future__ import annotations

import csv
import io
import json
import lzma

import numpy as np

FORMAT = 1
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


def encode(text: str) -> bytes:
    """The archive of a CSV text (header and rows); CodecError where decoding would not give it back."""
    terminator = "\r\n" if "\r\n" in text else "\n"
    table = list(csv.reader(io.StringIO(text, newline="")))
    if not table:
        raise CodecError("no header")
    header, body = table[0], table[1:]
    if any(len(r) != len(header) for r in body):
        raise CodecError("rows of different widths")
    kinds, parts, sizes = [], [], []
    for cells in (list(col) for col in zip(*body)) if body else ([] for _ in header):
        kind, column_parts = _encode_column(cells)
        kinds.append(kind)
        parts += column_parts
        sizes.append([len(p) for p in column_parts])
    meta = {"format": FORMAT, "columns": header, "kinds": kinds, "rows": len(body), "eol": terminator,
            "sizes": sizes}
    blob = lzma.compress(json.dumps(meta).encode("utf-8") + b"\n" + b"".join(parts), preset=PRESET)
    if decode(blob) != text:
        raise CodecError("the decoded table differs from the CSV text")
    return blob


def decode(blob: bytes) -> str:
    """The CSV text an archive was made from."""
    raw = lzma.decompress(blob)
    line_end = raw.index(b"\n")
    meta = json.loads(raw[:line_end])
    if meta.get("format") != FORMAT:
        raise CodecError(f"metrics archive format {meta.get('format')!r}, this code reads {FORMAT}")
    offset, columns = line_end + 1, []
    for kind, sizes in zip(meta["kinds"], meta["sizes"]):
        parts = []
        for size in sizes:
            parts.append(raw[offset: offset + size])
            offset += size
        columns.append(_decode_column(kind, parts, meta["rows"]))
    return _csv_text(meta["columns"], columns, meta["rows"], meta["eol"])
