"""Run a study: the missing samples of its row store on an executor, then the tables and figures.

:func:`run_study` is what ``softslip sweep`` and ``softslip run`` (of a scenario with ``[study]``)
call. It opens the row store (refusing a folder of another definition unless ``force``), runs
only the samples without a row, stores each row as it arrives, and at the end writes
``samples.csv``, ``samples.parquet``, ``study.json`` and the figures from the stored rows, so an
uninterrupted and a resumed study produce the same table.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .definition import StudyDefinition, StudyError
from .executors import Executor, SerialExecutor
from .samples import sample_at
from .store import RowStore
from .table import import_writers, write_tables
from .worker import SampleJob, flatten, run_sample

EXIT_OK = 0
EXIT_FAILED_SAMPLES = 3


@dataclass
class StudyResult:
    """A finished study.

    Attributes
    ----------
    out_dir : the study folder.
    definition : what was run.
    rows : every row, by index (the content of samples.csv).
    study : the content of study.json.
    n_run : samples run by this call (the others were stored by an earlier, interrupted one).
    wall_time_s : wall time of this call [s].
    figures : figure files written.
    """

    out_dir: Path
    definition: StudyDefinition
    rows: list[dict[str, Any]]
    study: dict[str, Any]
    n_run: int
    wall_time_s: float
    figures: list[Path] = field(default_factory=list)

    @property
    def counts(self) -> dict[str, int]:
        return dict(self.study["counts"])

    @property
    def n_failed(self) -> int:
        return sum(1 for r in self.rows if r["status_kind"] != "ok")

    @property
    def exit_code(self) -> int:
        """0 if every sample is ok, 3 if some are not (docs/studies.md)."""
        return EXIT_OK if self.n_failed == 0 else EXIT_FAILED_SAMPLES

    def summary_line(self) -> str:
        counts = ", ".join(f"{n} {k}" for k, n in self.counts.items()) or "none"
        slow = self.study.get("slowest")
        slow_txt = (
            f"; slowest #{slow['index']} {slow['label']} {slow['wall_time_s']:.2f} s"
            if slow
            else ""
        )
        resumed = len(self.rows) - self.n_run
        again = f" ({resumed} from an earlier run)" if resumed else ""
        return (
            f"{self.definition.name}: {len(self.rows)} samples{again}: {counts}{slow_txt}; "
            f"wall {self.wall_time_s:.1f} s -> {self.out_dir}"
        )


def _error_row(job: SampleJob, exc: BaseException) -> dict[str, Any]:
    """The row of a sample whose worker returned no row (e.g. Dask's KilledWorker)."""
    s = job.sample
    row: dict[str, Any] = {"index": s.index, "label": s.label, "seed": s.seed}
    for key, value in s.values.items():
        flatten(key, value, row)
    row.update(
        {
            "status_kind": "error",
            "status": f"error: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}",
            "status_cause": f"error: {type(exc).__name__}",
            "run_dir": "",
            "t_reached": float("nan"),
            "n_steps": -1,
            "wall_time_s": float("nan"),
        }
    )
    return row


def run_study(
    defn: StudyDefinition,
    out_dir: Path,
    executor: Executor | None = None,
    *,
    keep_runs: bool = False,
    force: bool = False,
    resume: bool = False,
    restart: bool = False,
    progress: bool = True,
    figures: bool = True,
    metrics: Sequence[str] | None = None,
) -> StudyResult:
    """Run the samples of ``defn`` that ``out_dir`` has no row for; write tables and figures.

    Parameters
    ----------
    defn : the validated study.
    out_dir : the study folder (created; see :mod:`softslip.study.store` for its layout).
    executor : where samples run (default: this process, one after the other).
    keep_runs : keep every sample's run folder in ``out_dir/runs`` (default: failures only).
    force : start again in a folder that holds another study's rows (they are deleted).
    resume : require that ``out_dir`` already holds this study (``--resume``).
    restart : delete every stored row first and run all samples (``softslip paper`` does).
    progress : a tqdm bar with samples done, failures and ETA.
    figures : write the figures into ``out_dir/figures``.
    metrics : the metrics the figures show (default: :data:`softslip.study.figures.DEFAULT_METRICS`).

    Raises StudyError for a folder of another definition, WorkerLost if a worker process dies,
    KeyboardInterrupt on Ctrl-C; in every case the rows stored so far are kept.
    """
    start = time.perf_counter()
    out_dir = Path(out_dir).resolve()
    if resume and not (out_dir / "definition.json").is_file():
        raise StudyError(f"--resume: {out_dir} holds no study (no definition.json)")
    if restart:
        RowStore(out_dir, defn).clear()
    store = RowStore.open(out_dir, defn, force=force)
    n = len(defn)
    done = store.done()
    executor = executor if executor is not None else SerialExecutor()
    base = defn.base
    runs_root = str(store.runs_dir)

    def jobs() -> Iterator[SampleJob]:
        for i in range(n):
            if i not in done:
                yield SampleJob(defn.name, defn.source, base, sample_at(defn, i), runs_root,
                                keep_runs)

    bar = None
    n_failed = 0
    if progress and len(done) < n:
        from tqdm import tqdm

        n_failed = sum(1 for i in done if store.get(i)["status_kind"] != "ok")
        bar = tqdm(total=n, initial=len(done), desc=defn.name, unit="sample", smoothing=0.1)
        bar.set_postfix(failed=n_failed)
    n_run = 0
    if executor.workers > 1 and len(done) < n:
        import_writers()  # while the workers start (their fork server warms up meanwhile)
    try:
        if len(done) < n:  # a finished study only rewrites its tables: no cluster is started
            with executor:
                for job, result in executor.imap_unordered(run_sample, jobs()):
                    row = result if isinstance(result, dict) else _error_row(job, result)
                    store.put(row)
                    n_run += 1
                    if bar is not None:
                        n_failed += row["status_kind"] != "ok"
                        bar.set_postfix(failed=n_failed, refresh=False)
                        bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    rows = store.rows()
    if len(rows) != n:  # cannot happen unless the folder is changed under the study
        raise StudyError(f"{out_dir}: {len(rows)} rows stored for {n} samples")
    wall = time.perf_counter() - start
    study = write_tables(
        out_dir,
        defn,
        rows,
        extra={"run": {**executor.describe(), "samples_run": n_run, "wall_time_s": wall,
                       "keep_runs": keep_runs}},
    )
    figs: list[Path] = []
    if figures:
        from .figures import study_figures

        figs = study_figures(out_dir / "figures", defn, rows, metrics=metrics)
    return StudyResult(out_dir, defn, rows, study, n_run, time.perf_counter() - start, figs)
