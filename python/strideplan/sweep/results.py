"""Reading a sweep's results: the rows, slices, the Pareto set, sensitivities, comparisons.

:func:`read_results` loads a dataset folder written by :func:`strideplan.sweep.run` (its chunk
files, each design once: a hash seen twice keeps its first row) as :class:`SweepResults`, a thin
layer over a ``pyarrow.Table``. :meth:`SweepResults.compare` puts two designs side by side in the
rows and arithmetic of :func:`strideplan.studies.compare_designs`, so the thesis's comparisons
(+100 g near the foot, another knee ratio, a longer link) are slices of a sweep.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from .._extras import require_extra
from ..errors import SweepConfigError, SweepDatasetError
from ..forcemap import METRIC_UNITS
from ..studies import comparison_rows
from .execution import META, PART_GLOB, meta_path
from .metrics import column_unit, speed_tag
from .space import parameter_unit

if TYPE_CHECKING:
    import pyarrow as pa

__all__ = ["SweepResults", "pareto_mask", "read_results"]

Sense = Literal["min", "max"]
# Force-map metrics that are not per-speed columns of a sweep: the speed is the column suffix, the
# estimate the top_speed_forcemap column.
_NOT_COLUMNS = ("velocity", "max_speed_estimate")
_STATUS_COLUMNS = ("hash", "status", "error")


def pareto_mask(values: NDArray[np.float64], senses: Sequence[Sense]) -> NDArray[np.bool_]:
    """Rows of ``values`` (n, k) not dominated by any other row, each column minimised
    (``"min"``) or maximised (``"max"``); rows holding NaN are never in the set. A row dominates
    another when it is no worse in every column and better in one; equal rows are all kept."""
    v = np.asarray(values, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != len(senses):
        raise SweepConfigError(f"need one sense per objective column, got {len(senses)}")
    sign = np.array([1.0 if s == "min" else -1.0 for s in senses])
    f = v * sign
    good = np.all(np.isfinite(f), axis=1)
    idx = np.flatnonzero(good)
    order = idx[np.lexsort(f[idx].T[::-1])]
    front: list[int] = []
    for i in order:  # sorted: no later row dominates an earlier one
        if front:
            kept = f[front]
            dominated = np.all(kept <= f[i], axis=1) & np.any(kept < f[i], axis=1)
            if dominated.any():
                continue
        front.append(int(i))
    mask = np.zeros(v.shape[0], dtype=bool)
    mask[front] = True
    return mask


class SweepResults:
    """The rows of a sweep (one per design) with the space's parameter and metric names."""

    def __init__(self, table: pa.Table, parameters: Sequence[str], metrics: Sequence[str]):
        self.table = table
        self.parameters = list(parameters)
        self.metrics = list(metrics)

    def __len__(self) -> int:
        return int(self.table.num_rows)

    def __repr__(self) -> str:
        st = self.column("status") if len(self) else np.array([])
        counts = {s: int((st == s).sum()) for s in ("ok", "invalid", "error")}
        return (
            f"SweepResults({len(self)} designs: {counts['ok']} ok, {counts['invalid']} invalid, "
            f"{counts['error']} error; parameters {self.parameters})"
        )

    def unit(self, column: str) -> str | None:
        """A column's unit: a parameter's (``"1"`` for a ratio, ``"name"`` for ``motor``), or the
        one its metric declares (:func:`strideplan.sweep.metrics.column_unit`); None if none."""
        if column in self.parameters:
            return parameter_unit(column)
        return column_unit(column)

    def column(self, name: str) -> NDArray[Any]:
        """One column as a numpy array (floats, or objects for text columns)."""
        if name not in self.table.column_names:
            raise SweepConfigError(
                f"no column {name!r}; the columns are {', '.join(self.table.column_names)}"
            )
        col = self.table.column(name)
        import pyarrow as pa

        if pa.types.is_floating(col.type):
            return np.asarray(col.to_numpy(zero_copy_only=False), dtype=np.float64)
        return np.asarray(col.to_pylist(), dtype=object)

    def rows(self) -> list[dict[str, Any]]:
        """The rows as dicts."""
        out: list[dict[str, Any]] = self.table.to_pylist()
        return out

    def _take(self, mask: NDArray[np.bool_]) -> SweepResults:
        import pyarrow as pa

        return SweepResults(
            self.table.filter(pa.array(mask, type=pa.bool_())), self.parameters, self.metrics
        )

    def ok(self) -> SweepResults:
        """The designs whose every metric was computed."""
        return self._take(self.column("status") == "ok")

    def where(self, **values: float | str) -> SweepResults:
        """The designs with these parameter values (floats compared to 1e-12 relative)."""
        mask = np.ones(len(self), dtype=bool)
        for name, want in values.items():
            if name not in self.parameters:
                raise SweepConfigError(
                    f"unknown parameter {name!r}; the sweep's: {self.parameters}"
                )
            col = self.column(name)
            if isinstance(want, str):
                mask &= col == want
            else:
                mask &= np.isclose(col, float(want), rtol=1e-12, atol=0.0)
        return self._take(mask)

    def pareto(self, objectives: Mapping[str, Sense]) -> SweepResults:
        """The non-dominated designs (status ok) for ``{column: "min" | "max"}``."""
        if not objectives:
            raise SweepConfigError("pareto: give at least one objective")
        for col, sense in objectives.items():
            if sense not in ("min", "max"):
                raise SweepConfigError(f"pareto.{col}: must be 'min' or 'max', got {sense!r}")
        ok = self.ok()
        values = np.column_stack([ok.column(c) for c in objectives])
        return ok._take(pareto_mask(values, list(objectives.values())))

    def sensitivity(
        self, metrics: Sequence[str] | None = None, parameters: Sequence[str] | None = None
    ) -> dict[str, dict[str, float]]:
        """Spearman's rank correlation of each metric with each numeric parameter over the ok
        designs (``scipy.stats.spearmanr``): +1 when the metric rises with the parameter across
        the space, -1 when it falls, near 0 when the parameter does not matter; NaN when either
        column is constant."""
        require_extra("sweep", "scipy", needed_by="SweepResults.sensitivity")
        from scipy.stats import spearmanr

        ok = self.ok()
        params = [p for p in (parameters or self.parameters) if p != "motor"]
        out: dict[str, dict[str, float]] = {}
        for m in metrics or self.metrics:
            y = ok.column(m)
            out[m] = {}
            for p in params:
                x = ok.column(p)
                keep = np.isfinite(x) & np.isfinite(y)
                if keep.sum() < 3 or np.ptp(x[keep]) == 0 or np.ptp(y[keep]) == 0:
                    out[m][p] = math.nan
                    continue
                out[m][p] = float(spearmanr(x[keep], y[keep]).statistic)
        return out

    def design_row(self, values: Mapping[str, float | str]) -> dict[str, Any]:
        """The one row with these parameter values."""
        hit = self.where(**values)
        if len(hit) != 1:
            raise SweepConfigError(f"{len(hit)} designs have {dict(values)}; need exactly one")
        return hit.rows()[0]

    def compare(
        self,
        a: Mapping[str, float | str],
        b: Mapping[str, float | str],
        *,
        velocity: float | None = None,
        labels: tuple[str, str] = ("A", "B"),
    ) -> list[dict[str, Any]]:
        """Designs ``a`` and ``b`` (their parameter values) side by side, as the rows of
        :func:`strideplan.studies.compare_designs`: each design's force-map metrics at
        ``velocity`` (default: the first swept speed) and ``max_speed_estimate`` (the
        ``top_speed_forcemap`` column), then the change (B - A) and the relative change."""
        tags = sorted({c.rsplit("_v", 1)[1] for c in self.metrics if "_v" in c})
        tag = speed_tag(velocity) if velocity is not None else (f"v{tags[0]}" if tags else "")
        metrics = []
        for values in (a, b):
            r = self.design_row(values)
            if f"propulsive_area_{tag}" not in r:
                raise SweepConfigError(f"the sweep has no force-map metrics at {tag[1:]} m/s")
            row = {"velocity": float(tag[1:])}
            row |= {k: r[f"{k}_{tag}"] for k in METRIC_UNITS if k not in _NOT_COLUMNS}
            row["max_speed_estimate"] = r.get("top_speed_forcemap", math.nan)
            metrics.append(row)
        return comparison_rows(metrics[0], metrics[1], labels)


def read_results(path: str | Path) -> SweepResults:
    """The results in a sweep's dataset folder, each design once. A chunk file that cannot be
    read, or whose columns differ from the others', raises
    :class:`~strideplan.errors.SweepDatasetError` naming it (a rerun of the sweep sets such a
    chunk aside and computes its designs again)."""
    require_extra("sweep", "pyarrow", needed_by="read_results (the sweep's Parquet files)")
    import pyarrow as pa
    import pyarrow.parquet as pq

    p = Path(path)
    mp = meta_path(p)
    if mp is None:
        raise SweepDatasetError(f"{str(p)!r} is not a sweep's dataset folder (no {META})")
    meta = json.loads(mp.read_text(encoding="utf-8"))
    parameters = list(meta["space"]["names"])
    parts = sorted(p.glob(PART_GLOB))
    if not parts:
        raise SweepDatasetError(f"the dataset {str(p)!r} holds no rows yet")
    tables = []
    for f in parts:
        try:
            tables.append(pq.read_table(f))
        except (OSError, pa.ArrowException) as exc:
            raise SweepDatasetError(
                f"cannot read the chunk {str(f)!r} ({' '.join(str(exc).split())}); rerun the "
                "sweep to set it aside and compute its designs again"
            ) from exc
        if not tables[-1].schema.equals(tables[0].schema) or "hash" not in tables[-1].schema.names:
            raise SweepDatasetError(
                f"the chunk {str(f)!r} has other columns than {str(parts[0])!r}; rerun the "
                "sweep to set the foreign one aside and compute its designs again"
            )
    table = pa.concat_tables(tables)
    hashes = table.column("hash").to_pylist()
    first: dict[str, int] = {}
    for i, h in enumerate(hashes):
        first.setdefault(h, i)
    if len(first) != len(hashes):
        table = table.take(pa.array(sorted(first.values()), type=pa.int64()))
    metrics = [c for c in table.column_names if c not in (*_STATUS_COLUMNS, *parameters)]
    return SweepResults(table, parameters, metrics)
