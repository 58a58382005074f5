"""Small file helpers shared by the package: atomic writes and CSV files with # comments."""

from __future__ import annotations

import contextlib
import csv
import os
import tempfile
from pathlib import Path
from typing import IO, Callable, Iterator


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_output(path: Path) -> Iterator[IO[bytes]]:
    """Yields a binary file object; on success it becomes ``path`` by a rename (so readers
    never see a half-written file), on an exception it is removed and ``path`` is untouched."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_bytes_atomic(path: Path, data: bytes) -> None:
    with atomic_output(path) as f:
        f.write(data)


def write_with(path: Path, writer: Callable[[IO[bytes]], None]) -> None:
    """Calls ``writer(file)`` on a temporary file that is renamed to ``path`` on success."""
    with atomic_output(path) as f:
        writer(f)


Rows = list[tuple[int, list[str]]]


def read_csv(path: Path, partial_tail: bool = False) -> tuple[list[str], Rows]:
    """Reads a CSV file whose lines starting with '#' are comments and whose first other line is
    the header. Returns the header and the data rows as (line number, fields); blank lines are
    skipped. Raises ValueError naming the file and line on a row with the wrong field count.

    With ``partial_tail``, a last line that has no newline and the wrong field count is dropped:
    files that grow by appended records (metrics.csv, snapshots/index.csv) may end in a record
    cut short by an interrupted run."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not a text file (byte {e.start} is not UTF-8)") from None
    lines = [(i + 1, line) for i, line in enumerate(text.splitlines())
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise ValueError(f"{path}: no header row (the file is empty or only has comments)")
    header = [h.strip() for h in next(csv.reader([lines[0][1]]))]
    data = []
    for k, (lineno, line) in enumerate(lines[1:], start=1):
        fields = next(csv.reader([line]))
        if len(fields) != len(header):
            if partial_tail and k == len(lines) - 1 and not text.endswith("\n"):
                break
            raise ValueError(f"{path}:{lineno}: {len(fields)} fields, the header has "
                             f"{len(header)} ({','.join(header)})")
        data.append((lineno, [f.strip() for f in fields]))
    return header, data


def to_float(text: str) -> float:
    """A CSV field as a float: empty means not available (NaN)."""
    return float(text) if text.strip() else float("nan")
