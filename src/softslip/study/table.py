"""The study's tables: ``samples.csv``, ``samples.parquet`` and ``study.json``.

Columns, in this order (docs/studies.md lists them with units):

* ``index``, ``label``, ``seed``: the sample (see :mod:`softslip.study.samples`);
* one column per varied key in ``--set`` form (``controller.K_s``); a list-valued key gets one
  column per element (``plant.link_length_scale[0]``);
* ``status_kind`` (:data:`softslip.study.worker.STATUS_KINDS`), ``status`` (the full message),
  ``run_dir`` (the kept run folder relative to the study folder, or empty);
* ``t_reached`` [s], ``n_steps``;
* every metric of the run's ``summary.json`` (a list metric such as ``peak_abs_tau`` gets one
  column per element); empty for a sample without a result;
* ``wall_time_s`` [s], last: the sample's wall time on its worker. It is the one column that is
  not reproducible (it depends on the machine and its load); every other value is a function of
  the study definition alone.

``samples.csv`` is written by the standard library (floats as ``repr``, which reads back to the
same double), so a study runs without the ``cluster`` extra; ``samples.parquet`` needs pandas
and pyarrow (``pip install 'softslip[cluster]'``) and is skipped, with a note in ``study.json``,
without them. Every file is written atomically.
"""

from __future__ import annotations

import csv
import io
import math
from collections import Counter
from pathlib import Path
from typing import Any

from ..results import atomic_write_bytes, atomic_write_text, dumps_json, software_versions
from .definition import StudyDefinition

NOT_REPRODUCIBLE = ("wall_time_s",)
"""Columns that depend on the machine and its load (excluded when comparing two runs)."""


def columns(rows: list[dict[str, Any]]) -> list[str]:
    """The table's columns: the union of the rows' keys in first-seen order, wall time last."""
    seen: dict[str, None] = {}
    for row in rows:
        for key in row:
            seen.setdefault(key, None)
    cols = [c for c in seen if c not in NOT_REPRODUCIBLE]
    return cols + [c for c in NOT_REPRODUCIBLE if c in seen]


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def csv_text(rows: list[dict[str, Any]]) -> str:
    """The CSV text of the rows (missing values empty, floats round-trip exactly)."""
    cols = columns(rows)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for row in rows:
        w.writerow([_cell(row.get(c)) for c in cols])
    return buf.getvalue()


def import_writers() -> None:
    """Import pandas and pyarrow now (the Parquet table's writer), if installed: a parallel
    study does it while its workers start instead of after its last sample."""
    for name in ("pandas", "pyarrow.parquet"):
        try:
            __import__(name)
        except ImportError:
            pass


def frame(rows: list[dict[str, Any]]) -> Any:
    """The rows as a pandas DataFrame (needs the cluster extra)."""
    import pandas as pd

    cols = columns(rows)
    return pd.DataFrame([[row.get(c) for c in cols] for row in rows], columns=cols)


def write_parquet(path: Path, rows: list[dict[str, Any]]) -> None:
    """Write the rows to a Parquet file atomically (pandas + pyarrow)."""
    buf = io.BytesIO()
    frame(rows).to_parquet(buf, engine="pyarrow", index=False)
    atomic_write_bytes(path, buf.getvalue())


def read_table(out_dir: Path) -> Any:
    """A finished study's table as a DataFrame (samples.parquet, else samples.csv)."""
    import pandas as pd

    out_dir = Path(out_dir)
    if (out_dir / "samples.parquet").is_file():
        return pd.read_parquet(out_dir / "samples.parquet")
    return pd.read_csv(out_dir / "samples.csv")  # "" and "nan" read as NaN


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Counts by status kind, by full status (the 20 most common), and the slowest sample."""
    kinds = Counter(r["status_kind"] for r in rows)
    statuses = Counter(r["status"] for r in rows)
    slow = max(rows, key=lambda r: r.get("wall_time_s", 0.0), default=None)
    return {
        "n_samples": len(rows),
        "counts": dict(sorted(kinds.items())),
        "statuses": dict(statuses.most_common(20)),
        "slowest": None
        if slow is None
        else {k: slow[k] for k in ("index", "label", "wall_time_s", "status")},
        "sample_time_total_s": math.fsum(r.get("wall_time_s", 0.0) for r in rows),
    }


def write_tables(
    out_dir: Path,
    defn: StudyDefinition,
    rows: list[dict[str, Any]],
    extra: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Write samples.csv, samples.parquet (if pyarrow is there) and study.json; return the latter."""
    out_dir = Path(out_dir)
    atomic_write_text(out_dir / "samples.csv", csv_text(rows))
    files = ["samples.csv"]
    parquet_note = None
    try:
        write_parquet(out_dir / "samples.parquet", rows)
        files.append("samples.parquet")
    except ImportError as exc:
        (out_dir / "samples.parquet").unlink(missing_ok=True)
        parquet_note = f"samples.parquet not written: {exc} (pip install 'softslip[cluster]')"
    study = {
        "scenario": defn.name,
        "study": defn.study_table(),
        "digest": defn.digest(),
        "definition": defn.to_json(),
        "varied_keys": defn.varied_keys(),
        **summarise(rows),
        "columns": columns(rows),
        "not_reproducible_columns": list(NOT_REPRODUCIBLE),
        "files": files,
        "versions": software_versions(),
        **(extra or {}),
    }
    if parquet_note:
        study["notes"] = [parquet_note]
    atomic_write_text(out_dir / "study.json", dumps_json(study))  # strict JSON: NaN -> null
    return study
