"""Reading a run's CSV files into numpy arrays, by column name.

``trials.csv`` and ``eval.csv`` are read by their header (new columns go at the end, so a
reader by name keeps working); a file whose ``schema_version`` this package does not know is
refused rather than misread.
"""

from __future__ import annotations

import csv
import os
from typing import Dict, Iterable, Union

import numpy as np

from ._visuomotor import EVAL_SCHEMA_VERSION, TRIALS_SCHEMA_VERSION

PathLike = Union[str, "os.PathLike[str]"]

#: Columns of trials.csv that hold text (the rest are numbers; an empty field is NaN).
TRIALS_TEXT = frozenset({"status", "note", "detail", "executed"})
#: Columns of trials.csv that hold integers.
TRIALS_INT = frozenset({"trial", "jacobian_skipped", "learning_step", "schema_version"})


def _file(out: PathLike, name: str) -> str:
    out = os.fspath(out)
    return out if os.path.basename(out) == name and os.path.isfile(out) else os.path.join(out, name)


def _columns(
    path: str, known: int, text: Iterable[str], ints: Iterable[str], int_suffix: str = ""
) -> Dict[str, np.ndarray]:
    text, ints = set(text), set(ints)
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty file (no header)")
    header, body = rows[0], rows[1:]
    if "schema_version" not in header:
        raise ValueError(f"{path}: no schema_version column (not a visuomotor results file?)")
    k = header.index("schema_version")
    for line, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise ValueError(
                f"{path}:{line}: {len(row)} fields, the header has {len(header)}"
            )
        if row[k] != str(known):
            raise ValueError(
                f"{path}:{line}: schema_version {row[k]!r}; this visuomotor package reads "
                f"version {known} (a newer package may read it)"
            )
    out: Dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        col = [row[j] for row in body]
        if name in text:
            out[name] = np.array(col, dtype=object)
        elif name in ints or (int_suffix and name.endswith(int_suffix)):
            try:
                out[name] = np.array([int(v) for v in col], dtype=np.int64)
            except ValueError as e:
                raise ValueError(f"{path}: column {name}: {e}") from None
        else:
            try:
                out[name] = np.array(
                    [float(v) if v != "" else np.nan for v in col], dtype=np.float64
                )
            except ValueError as e:
                raise ValueError(f"{path}: column {name}: {e}") from None
    return out


def read_trials(out: PathLike) -> Dict[str, np.ndarray]:
    """``OUT/trials.csv`` (or the file itself) as a dict column name -> numpy array.

    Text columns (``status``, ``note``, ``detail``, ``executed``) are object arrays of str;
    ``trial``, ``jacobian_skipped``, ``learning_step``, ``schema_version`` are int64; every
    other column is float64 with NaN for an empty field (a failed trial's missing errors).
    Raises ValueError for a schema_version this package does not know.
    """
    return _columns(_file(out, "trials.csv"), TRIALS_SCHEMA_VERSION, TRIALS_TEXT, TRIALS_INT)


def read_eval(out: PathLike) -> Dict[str, np.ndarray]:
    """``OUT/eval.csv`` (the held-out evaluation, or the file itself) as a dict column name ->
    numpy array: ``step``, ``trial``, ``*_failed`` and ``schema_version`` int64, the errors
    (mm) float64 (NaN where no test target was reached). Raises ValueError for a
    schema_version this package does not know."""
    return _columns(
        _file(out, "eval.csv"),
        EVAL_SCHEMA_VERSION,
        (),
        ("step", "trial", "schema_version"),
        int_suffix="_failed",
    )
