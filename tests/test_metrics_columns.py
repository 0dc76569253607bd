"""The column-wise metrics archive (curiosity_rl/metrics_columns.py) and its use by csv_logging."""

import csv
import io
import json
import lzma

import numpy as np
import pytest

from curiosity_rl import csv_logging as L
from curiosity_rl import metrics_columns as M


def _metrics_text(rows: int = 300, terminator: str = "\r\n", seed: int = 1) -> str:
    """A metrics.csv as CsvLogWriter writes it: ints, float32 values as Python floats, float64 losses,
    a column that appears mid-run (empty before), a text column with a comma."""
    rng = np.random.default_rng(seed)
    out = io.StringIO(newline="")
    writer = csv.writer(out, lineterminator=terminator)
    writer.writerow(["iteration", "env_steps", "wall_s", "Metrics/success_rate", "Loss/value", "late", "note"])
    for i in range(rows):
        writer.writerow([i, 12288 * (i + 1), round(0.37 * i + rng.random(), 3),
                         float(np.float32(rng.random())), float(rng.normal()),
                         "" if i < rows // 2 else float(np.float32(rng.random())), "a, b" if i % 7 == 0 else "x"])
    return out.getvalue()


@pytest.mark.parametrize("terminator", ["\r\n", "\n"])
def test_decoding_gives_the_text_back_byte_for_byte(terminator):
    text = _metrics_text(terminator=terminator)
    blob = M.encode(text)
    assert M.decode(blob) == text
    meta = json.loads(lzma.decompress(blob).split(b"\n", 1)[0])
    assert meta["kinds"] == ["int", "int", "f8", "f4", "f8", "f4", "text"]
    assert meta["sizes"][5][0] == 300  # the mid-run column's empty-cell mask


def test_half_the_size_of_the_text_archive():
    text = _metrics_text(rows=2000)
    text_xz = lzma.compress(text.encode(), preset=M.PRESET)
    assert len(M.encode(text)) < 0.75 * len(text_xz)


@pytest.mark.parametrize("text, reason", [
    ("a,b\r\n1,2\r\n3\r\n", "rows of different widths"),
    ('a,b\r\n1,"x\ny"\r\n', "line break"),
    ("", "no header"),
])
def test_tables_it_cannot_keep_are_refused(text, reason):
    with pytest.raises(M.CodecError, match=reason):
        M.encode(text)


def test_cells_that_only_look_numeric_are_kept_as_text():
    text = "a,b,c\r\n007,1.50,0\r\n8,2.0,0.5\r\n"  # a leading zero, a trailing zero, an int beside a float
    blob = M.encode(text)
    assert M.decode(blob) == text
    assert json.loads(lzma.decompress(blob).split(b"\n", 1)[0])["kinds"] == ["text", "text", "text"]


def test_csv_logging_archives_inflates_and_falls_back_to_text(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    text = _metrics_text()
    (run / L.METRICS_FILE).write_bytes(text.encode())
    rows = L.read_metrics(run / L.METRICS_FILE)
    archive = L.compress_metrics(run)
    assert archive.name == L.METRICS_ARCHIVE and not (run / L.METRICS_FILE).exists()
    assert L.metrics_file(run) == archive and L.find_metrics(tmp_path) == [run]
    assert L.read_metrics(run / L.METRICS_FILE) == rows  # the plain name resolves to the archive
    assert L.inflate_metrics(run).read_bytes() == text.encode() and not archive.exists()
    # a table the columns cannot keep goes to metrics.csv.xz, and an archive of the other name goes away
    L.write_metrics_archive(text, run)
    odd = 'a,b\r\n1,"x\ny"\r\n'
    fallback = L.write_metrics_archive(odd, run)
    assert fallback.name == L.TEXT_ARCHIVE and not (run / L.METRICS_ARCHIVE).exists()
    (run / L.METRICS_FILE).unlink()
    assert L.metrics_text(run / L.METRICS_FILE) == odd


def _fork_texts(rows: int = 400, fork_at: int = 250) -> tuple[str, str]:
    """(parent, fork): the fork starts with the parent's first `fork_at` rows, then goes its own way."""
    parent, other = _metrics_text(rows).split("\r\n"), _metrics_text(rows, seed=2).split("\r\n")
    fork = parent[: fork_at + 1] + [line for line in other[fork_at + 1:] if line]
    return "\r\n".join(parent), "\r\n".join(fork) + "\r\n"


def test_a_fork_keeps_only_its_own_rows_and_reads_its_base():
    parent, fork = _fork_texts()
    assert M.shared_rows(fork, parent) == 250
    blob = M.encode(fork, ("../parent/metrics.csv", parent))
    assert M.base_reference(blob) == "../parent/metrics.csv" and M.base_reference(M.encode(parent)) is None
    assert len(blob) < 0.6 * len(M.encode(fork))
    assert M.decode(blob, lambda reference: parent) == fork
    with pytest.raises(M.CodecError, match="starts with 250 rows of '../parent/metrics.csv'"):
        M.decode(blob)
    # a base whose shared rows changed is refused, not mixed in
    changed = parent.replace(parent.split("\r\n")[100], parent.split("\r\n")[101], 1)
    with pytest.raises(M.CodecError, match="no longer starts with the 250 rows"):
        M.decode(blob, lambda reference: changed)
    with pytest.raises(M.CodecError, match="shares no leading rows"):
        M.encode(fork, ("x", "iteration,other\r\n1,2\r\n"))


def test_csv_logging_reads_a_fork_through_its_base_archived_or_plain(tmp_path):
    parent_text, fork_text = _fork_texts()
    parent, fork, stranger = tmp_path / "parent", tmp_path / "fork", tmp_path / "stranger"
    for run, text in ((parent, parent_text), (fork, fork_text), (stranger, _metrics_text(30, seed=3))):
        run.mkdir()
        (run / L.METRICS_FILE).write_bytes(text.encode())
    L.compress_metrics(parent)
    (fork / L.METRICS_FILE).unlink()
    archive = L.write_metrics_archive(fork_text, fork, base=parent)
    assert M.base_reference(archive.read_bytes()) == "../parent/metrics.csv"
    assert L.metrics_text(fork / L.METRICS_FILE) == fork_text
    L.inflate_metrics(parent)  # a resumed base: its plain metrics.csv serves as well, with rows appended
    (parent / L.METRICS_FILE).write_bytes(parent_text.encode() + b"400,1,2,3,4,5,x\r\n")
    assert L.metrics_text(archive) == fork_text
    with pytest.raises(ValueError, match="does not start with any of its rows"):
        L.write_metrics_archive(fork_text, fork, base=stranger)
    with pytest.raises(FileNotFoundError, match="no metrics.csv or archive there"):
        L.write_metrics_archive(fork_text, fork, base=tmp_path / "nowhere")
    (parent / L.METRICS_FILE).unlink()
    with pytest.raises(FileNotFoundError, match="which is missing"):
        L.metrics_text(archive)


def test_bases_that_form_a_cycle_are_refused(tmp_path):
    parent_text, fork_text = _fork_texts()
    a, b = tmp_path / "a", tmp_path / "b"
    for run in (a, b):
        run.mkdir()
    (b / L.METRICS_FILE).write_bytes(parent_text.encode())
    L.write_metrics_archive(fork_text, a, base=b)
    blob = M.encode(parent_text, ("../a/metrics.csv", fork_text))  # b's rows from a, a's from b
    (b / L.METRICS_FILE).unlink()
    (b / L.METRICS_ARCHIVE).write_bytes(blob)
    with pytest.raises(M.CodecError, match="form a cycle"):
        L.metrics_text(a / L.METRICS_ARCHIVE)
