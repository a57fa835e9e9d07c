"""Sweep configuration files (TOML): the design space, sampling, metrics, settings and outputs.

Every key is checked before any work starts; a malformed file raises
:class:`~strideplan.errors.SweepConfigError` naming the offending key, and a sweep larger than a
limit (:data:`MAX_DESIGNS` designs, :data:`MAX_FORCE_CELLS` force cells, :data:`MAX_CONFIGS`
workspace configurations) :class:`~strideplan.errors.SizeLimitError` naming the limit, before
any design is sampled (``strideplan sweep`` exits 2 with either). The format is documented in docs/sweeps.md; ``examples/sweep_front.toml`` is a
complete example.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import SizeLimitError, StrideplanError, SweepConfigError
from ..leg import Leg
from .metrics import Metric, Settings, columns, resolve_metrics
from .motors import motor_from_dict
from .results import Sense
from .space import Design, DesignSpace, Parameter

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = [
    "MAX_CONFIGS",
    "MAX_DESIGNS",
    "MAX_FORCE_CELLS",
    "SweepConfig",
    "load_config",
    "parse_config",
]

#: Most designs of a sweep (``n``, or the grid's combinations) unless ``max_designs`` (the CLI's
#: --max-designs) says otherwise: a million rows are a few hundred MB of results and days of
#: ``top_speed`` on a few cores.
MAX_DESIGNS = 1_000_000
#: Most cells of each design's force grid (``metrics.grid``, NX x NY) unless ``max_cells`` says
#: otherwise: the limit of ``strideplan forcemap --max-cells``.
MAX_FORCE_CELLS = 4_000_000
#: Most workspace configurations per design (``metrics.n_configs``) unless ``max_configs`` says
#: otherwise: the limit of ``strideplan forcemap --max-configs``.
MAX_CONFIGS = 100_000

_SECTIONS = {"sweep", "parameters", "metrics", "motors", "pareto", "output"}
_SWEEP_KEYS = {"base", "sampling", "n", "seed", "points"}
_METRIC_KEYS = {
    "names",
    "speeds",
    "grid",
    "n_configs",
    "fx_range",
    "fy_range",
    "gallop_contact",
    "gallop_stride",
    "gallop_duration",
}
_OUTPUT_KEYS = {"path", "figure", "chunk_size"}


@dataclass
class SweepConfig:
    """A parsed sweep configuration."""

    space: DesignSpace
    designs: list[Design]
    metrics: list[Metric]
    settings: Settings
    out: Path
    figure: Path | None = None
    chunk_size: int | None = None
    pareto: dict[str, Sense] = field(default_factory=dict)


def _unknown(section: str, table: Mapping[str, Any], known: set[str]) -> None:
    for key in table:
        if key not in known:
            raise SweepConfigError(
                f"[{section}] unknown key {key!r}; the keys are {', '.join(sorted(known))}"
            )


def _number(key: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise SweepConfigError(f"{key}: expected a finite number, got {v!r}")
    return float(v)


def _pair(key: str, v: Any) -> tuple[float, float]:
    if not isinstance(v, list) or len(v) != 2:
        raise SweepConfigError(f"{key}: expected [lo, hi], got {v!r}")
    return _number(key, v[0]), _number(key, v[1])


def _parameter(name: str, spec: Any, points: int) -> Parameter:
    key = f"parameters.{name}"
    if isinstance(spec, list) and spec and all(isinstance(s, str) for s in spec):
        return Parameter(name, values=tuple(spec))
    if isinstance(spec, list):
        if len(spec) != 2:
            raise SweepConfigError(
                f"{key}: a range is [lo, hi]; a list of values goes in {{values = [...]}}"
            )
        lo, hi = _pair(key, spec)
        return Parameter(name, lo, hi, points=points)
    if isinstance(spec, dict):
        _unknown(key, spec, {"range", "values", "points"})
        if ("range" in spec) == ("values" in spec):
            raise SweepConfigError(f"{key}: give either range = [lo, hi] or values = [...]")
        if "values" in spec:
            vals = spec["values"]
            if not isinstance(vals, list):
                raise SweepConfigError(f"{key}.values: expected a list, got {vals!r}")
            return Parameter(name, values=tuple(vals))
        lo, hi = _pair(f"{key}.range", spec["range"])
        n = spec.get("points", points)
        if not isinstance(n, int) or isinstance(n, bool):
            raise SweepConfigError(f"{key}.points: expected an integer, got {n!r}")
        return Parameter(name, lo, hi, points=n)
    raise SweepConfigError(f"{key}: expected [lo, hi], a list of names or a table, got {spec!r}")


def _base(spec: Any, where: Path) -> tuple[Leg, str]:
    if spec in (None, "front"):
        return Leg.front(), "front"
    if spec == "rear":
        return Leg.rear(), "rear"
    if not isinstance(spec, str):
        raise SweepConfigError(
            f"sweep.base: expected 'front', 'rear' or a leg JSON file, got {spec!r}"
        )
    import json

    path = (where / spec) if not Path(spec).is_absolute() else Path(spec)
    try:
        return Leg.from_dict(json.loads(path.read_text(encoding="utf-8"))), path.stem
    except (OSError, ValueError, StrideplanError) as exc:
        raise SweepConfigError(f"sweep.base: cannot read the leg file {spec!r}: {exc}") from exc


def _cap(key: str, what: str, count: int, limit: int, name: str, option: str) -> None:
    """Refuse ``count`` above ``limit``: :class:`SizeLimitError` naming the key, the limit and how
    to raise it."""
    if count > limit:
        raise SizeLimitError(
            f"{key}: {count:,} {what} exceed the limit of {limit:,} ({name}); shrink the sweep, "
            f"or raise the limit with {option} if the memory and time allow it"
        )


def parse_config(
    data: Mapping[str, Any],
    where: Path = Path(),
    *,
    max_designs: int = MAX_DESIGNS,
    max_cells: int = MAX_FORCE_CELLS,
    max_configs: int = MAX_CONFIGS,
) -> SweepConfig:
    """A :class:`SweepConfig` from parsed TOML; relative paths are taken from ``where``. The
    designs (``n``, or the grid's combinations), each force grid's cells and the workspace
    configurations are refused above ``max_designs``, ``max_cells`` and ``max_configs``
    (:class:`~strideplan.errors.SizeLimitError`) before any design is sampled."""
    _unknown("top level", data, _SECTIONS)
    for section, table in data.items():
        if not isinstance(table, dict):
            raise SweepConfigError(f"{section}: expected a table [{section}], got {table!r}")
    sw = data.get("sweep", {})
    _unknown("sweep", sw, _SWEEP_KEYS)
    base, base_name = _base(sw.get("base"), where)
    points = sw.get("points", 5)
    if not isinstance(points, int) or isinstance(points, bool) or points < 2:
        raise SweepConfigError(f"sweep.points: expected an integer >= 2, got {points!r}")
    motors = {}
    for name, spec in data.get("motors", {}).items():
        if not isinstance(spec, dict):
            raise SweepConfigError(f"motors.{name}: expected a table of the motor's constants")
        motors[name] = motor_from_dict(name, spec)
    params_spec = data.get("parameters", {})
    if not params_spec:
        raise SweepConfigError("[parameters] is missing or empty: name at least one parameter")
    params = [_parameter(n, s, points) for n, s in params_spec.items()]
    space = DesignSpace(params, base=base, base_name=base_name, motors=motors)

    mt = data.get("metrics", {})
    _unknown("metrics", mt, _METRIC_KEYS)
    names = mt.get("names", ["leg_mass", "foot_inertia", "force_map", "top_speed"])
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise SweepConfigError(f"metrics.names: expected a list of metric names, got {names!r}")
    metrics = resolve_metrics(names)
    kw: dict[str, Any] = {}
    if "speeds" in mt:
        sp = mt["speeds"]
        if not isinstance(sp, list) or not sp:
            raise SweepConfigError(f"metrics.speeds: expected a list of speeds [m/s], got {sp!r}")
        kw["speeds"] = tuple(_number("metrics.speeds", v) for v in sp)
    if "grid" in mt:
        g = mt["grid"]
        if not (
            isinstance(g, list)
            and len(g) == 2
            and all(isinstance(x, int) and not isinstance(x, bool) for x in g)
        ):
            raise SweepConfigError(f"metrics.grid: expected [nx, ny] integers, got {g!r}")
        if min(g) >= 2:  # smaller grids are refused by Settings, naming the key
            _cap(
                "metrics.grid",
                "force cells",
                g[0] * g[1],
                max_cells,
                "MAX_FORCE_CELLS",
                "--max-cells",
            )
        kw["grid"] = (g[0], g[1])
    if "n_configs" in mt:
        nc = mt["n_configs"]
        if not isinstance(nc, int) or isinstance(nc, bool):
            raise SweepConfigError(f"metrics.n_configs: expected an integer, got {nc!r}")
        _cap("metrics.n_configs", "configurations", nc, max_configs, "MAX_CONFIGS", "--max-configs")
        kw["n_configs"] = nc
    for key in ("fx_range", "fy_range"):
        if key in mt:
            kw[key] = _pair(f"metrics.{key}", mt[key])
    for key in ("gallop_contact", "gallop_stride", "gallop_duration"):
        if key in mt:
            kw[key] = _number(f"metrics.{key}", mt[key])
    try:
        settings = Settings(**kw)
    except SweepConfigError as exc:
        raise SweepConfigError(f"metrics.{exc}") from exc

    sampling = sw.get("sampling", "grid")
    if sampling not in ("grid", "sobol", "halton"):
        raise SweepConfigError(f"sweep.sampling: 'grid', 'sobol' or 'halton', got {sampling!r}")
    n = sw.get("n", 256)
    seed = sw.get("seed", 0)
    for key, v in (("sweep.n", n), ("sweep.seed", seed)):
        if not isinstance(v, int) or isinstance(v, bool) or v < (1 if key == "sweep.n" else 0):
            raise SweepConfigError(f"{key}: expected a positive integer, got {v!r}")
    if sampling == "grid":
        combinations = math.prod(len(p.values) if p.values else p.points for p in params)
        _cap(
            "the grid of [parameters]",
            "designs",
            combinations,
            max_designs,
            "MAX_DESIGNS",
            "--max-designs",
        )
    else:
        _cap("sweep.n", "designs", n, max_designs, "MAX_DESIGNS", "--max-designs")
    designs = space.sample(n, sampling, seed=seed)

    out_t = data.get("output", {})
    _unknown("output", out_t, _OUTPUT_KEYS)
    if "path" not in out_t:
        raise SweepConfigError("output.path: missing (the Parquet dataset folder to write)")
    out = where / str(out_t["path"])
    figure = where / str(out_t["figure"]) if "figure" in out_t else None
    chunk = out_t.get("chunk_size")
    if chunk is not None and (not isinstance(chunk, int) or chunk < 1):
        raise SweepConfigError(f"output.chunk_size: expected an integer >= 1, got {chunk!r}")
    pareto: dict[str, Sense] = {}
    known = columns(metrics, settings)
    for col, sense in data.get("pareto", {}).items():
        if col not in known:
            raise SweepConfigError(
                f"pareto.{col}: not a metric column; the metrics give {', '.join(known)}"
            )
        if sense not in ("min", "max"):
            raise SweepConfigError(f"pareto.{col}: expected 'min' or 'max', got {sense!r}")
        pareto[col] = "min" if sense == "min" else "max"
    return SweepConfig(space, designs, metrics, settings, out, figure, chunk, pareto)


def load_config(
    path: str | Path,
    *,
    max_designs: int = MAX_DESIGNS,
    max_cells: int = MAX_FORCE_CELLS,
    max_configs: int = MAX_CONFIGS,
) -> SweepConfig:
    """Read and check a TOML sweep configuration (relative paths from its folder; the limits as
    in :func:`parse_config`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepConfigError(f"cannot read the sweep config {str(p)!r}: {exc}") from exc
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SweepConfigError(f"{p.name} is not valid TOML: {exc}") from exc
    return parse_config(
        data, p.parent, max_designs=max_designs, max_cells=max_cells, max_configs=max_configs
    )
