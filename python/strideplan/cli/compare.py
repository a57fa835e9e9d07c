"""``strideplan compare``: two leg designs by their weighted force maps (thesis 5.1).

Design B is ``--other`` or design A changed by ``--variant`` specs (repeatable, applied in
order): ``link:INDEX:DELTA_M`` (lengthen a link), ``mass:KG[:AT_M]`` (point mass on the distal
link, default 90 % of its length), ``gear:RATIO`` (knee gear ratio; seed 5.8), ``friction:MU``.
"""

from __future__ import annotations

import argparse
import math

from ..errors import StrideplanError
from ..forcemap import METRIC_UNITS
from ..leg import Leg
from .common import add_verb, load_leg, print_json, show_progress
from .legs import (
    add_figure_and_csv_options,
    add_size_options,
    add_velocity_option,
    check_map_size,
    figure_and_csv,
    reports_bad_input,
    speed,
)

__all__ = ["add_parser", "apply_variant", "run"]

_VARIANTS_HELP = """\
design variants for --variant (repeatable, applied in order to design A):
  link:INDEX:DELTA  lengthen link INDEX (0 = humerus, 1 = radius of the presets) by DELTA [m]
  mass:KG[:AT]      add a point mass KG [kg] on the distal link, AT [m] from its proximal joint
                    (default 90 % of its length: near the foot)
  gear:RATIO        set the knee's gear ratio to RATIO (an absolute ratio, e.g. gear:7 for
                    7:1; the presets have 5.8:1); the knee torque limit scales with it
  friction:MU       set the foot's friction coefficient to MU"""

#: The compared metrics (their units: :data:`strideplan.forcemap.METRIC_UNITS`).
_METRICS = ("propulsive_area", "envelope_area", "Fby_max", "max_speed_estimate")


def apply_variant(leg: Leg, spec: str) -> Leg:
    """Apply one ``compare --variant`` spec (see ``strideplan compare --help``)."""
    from ..studies import add_point_mass, lengthen_link, regear_knee

    kind, _, rest = spec.partition(":")
    vals = rest.split(":") if rest else []
    try:
        if kind == "link" and len(vals) == 2:
            index = int(vals[0])
            n = len(leg.links)
            if not 0 <= index < n:
                names = ", ".join(f"{i} = {lk.name}" for i, lk in enumerate(leg.links))
                raise StrideplanError(
                    f"bad variant {spec!r}: the {leg.name} leg has no link {index}; "
                    f"its links are {names}"
                )
            return lengthen_link(leg, index, _finite(vals[1], spec))
        if kind == "mass" and len(vals) in (1, 2):
            at = _finite(vals[1], spec) if len(vals) == 2 else None
            return add_point_mass(leg, _finite(vals[0], spec), at=at)
        if kind == "gear" and len(vals) == 1:
            return regear_knee(leg, _finite(vals[0], spec))
        if kind == "friction" and len(vals) == 1:
            mu = _finite(vals[0], spec)
            if not mu > 0:
                raise StrideplanError(f"bad variant {spec!r}: the friction must be > 0")
            return leg.replace(friction=mu, name=f"{leg.name} mu={vals[0]}")
    except ValueError as exc:
        if isinstance(exc, StrideplanError):
            raise
        raise StrideplanError(f"bad variant {spec!r}: {exc}") from exc
    raise StrideplanError(
        f"bad variant {spec!r}; use link:INDEX:DELTA, mass:KG[:AT], gear:RATIO or friction:MU"
    )


def _finite(text: str, spec: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise StrideplanError(f"bad variant {spec!r}: {text!r} must be a finite number")
    return value


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``compare`` verb."""
    p = add_verb(
        subparsers,
        "compare",
        run,
        help="two leg designs: change in propulsive area and maximum-speed estimate",
        description="""\
Compare two leg designs by their weighted force maps at one speed (thesis 5.1): the
envelope and propulsive areas [N^2], F_by,max [N] and the maximum-speed estimate [m/s] of
A and B and their relative change. Design B is --other, or A changed by --variant.
Writes compare.csv and compare.<format> into --out (existing files are replaced).

"""
        + _VARIANTS_HELP,
    )
    p.add_argument("--leg", default="front", help="design A: front, rear, or a leg JSON file")
    p.add_argument(
        "--other", default=None, help="design B as a leg (default: A changed by --variant)"
    )
    p.add_argument(
        "--variant",
        action="append",
        default=[],
        help="link:INDEX:DELTA, mass:KG[:AT], gear:RATIO or friction:MU (repeatable; see above)",
    )
    add_velocity_option(p)
    p.add_argument("--configs", type=int, default=400, help="about this many configurations")
    add_figure_and_csv_options(p, "print both designs' metrics as JSON")
    add_size_options(p, grid=False)


@reports_bad_input("compare")
def run(args: argparse.Namespace) -> int:
    """Compare design A with design B (``--other`` or A with ``--variant``s)."""
    from ..studies import compare_designs

    fig, csv_path = figure_and_csv(args, "compare")
    v = speed(args.velocity)
    check_map_size(args, None)
    a = load_leg(args.leg)
    b = load_leg(args.other, "--other") if args.other else a
    for spec in args.variant:
        b = apply_variant(b, spec)
    if b is a:
        raise StrideplanError("give --other or at least one --variant")
    st = compare_designs(
        a,
        b,
        velocity=v,
        n_configs=args.configs,
        figure_path=fig,
        csv_path=csv_path,
        progress=show_progress(args),
    )
    ra, rb, rel = st.rows[0], st.rows[1], st.rows[3]
    if args.json:
        print_json(
            {
                "velocity": v,
                "a": {k: _number(ra[k]) for k in _METRICS},
                "b": {k: _number(rb[k]) for k in _METRICS},
                "relative_change": {k: _number(rel[k]) for k in _METRICS},
                "csv": str(csv_path),
                "figure": str(fig),
            }
        )
        return 0
    for key in _METRICS:
        unit = METRIC_UNITS[key]
        change = f"({100 * rel[key]:+.2f} %)" if math.isfinite(rel[key]) else "(no relative change)"
        print(f"{key:20s} {ra[key]:12.6g} -> {rb[key]:12.6g} {unit:4s} {change}")
    print(f"wrote {csv_path} and {fig}")
    return 0


def _number(value: float) -> float | None:
    """A metric for JSON: None where it is not a finite number (no relative change)."""
    return float(value) if math.isfinite(value) else None
