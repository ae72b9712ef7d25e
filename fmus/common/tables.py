"""Numeric CSV tables (a header line, then rows of numbers) for profiles and irregularities.

One reader for every table a model loads, so every file error is reported the same way:
``read_table`` raises ``TableError`` with a one-line description; the caller turns it into
a ParameterError naming its own parameter.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


_WORDS = {2: "two", 3: "three", 4: "four", 5: "five", 6: "six"}


class TableError(ValueError):
    """What is wrong with a table file (one line, no path: the caller adds it)."""


def read_table(path: str | Path, columns: int | tuple[int, ...], what: str) -> np.ndarray:
    """Rows of ``columns`` finite numbers after one header line, as a (rows, columns) array.

    ``columns`` is the count, or a tuple of the allowed counts (every row of a file has the
    count of its first row).  ``what`` names the columns for messages ("position, lateral,
    vertical [m]").  Blank lines are skipped; at least two data rows and strictly increasing
    first-column values are required.
    """
    allowed = (columns,) if isinstance(columns, int) else tuple(columns)
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise TableError(f"cannot be read ({exc.__class__.__name__}: {exc})") from None
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        try:
            row = [float(c) for c in line.split(",")]
            ok = len(row) in allowed and all(math.isfinite(c) for c in row)
            if ok and rows and len(row) != len(rows[0]):
                allowed, ok = (len(rows[0]),), False
        except ValueError:
            ok = False
        if not ok:
            count = " or ".join(_WORDS.get(c, str(c)) for c in allowed)
            raise TableError(f"line {number} is not {count} finite numbers separated by "
                             f"commas ({what}): {line!r}")
        rows.append(row)
    if len(rows) < 2:
        raise TableError(f"has {len(rows)} data rows; at least 2 rows after the header line")
    table = np.array(rows)
    bad = np.flatnonzero(np.diff(table[:, 0]) <= 0.0)
    if bad.size:
        raise TableError(f"first column is not strictly increasing (data row {bad[0] + 2} at "
                         f"{table[bad[0] + 1, 0]:g})")
    return table
