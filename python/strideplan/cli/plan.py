"""``strideplan plan``: plan a stride from a table and show the touchdown, torques and margins.

The C++ core picks the feasible touchdown of largest effort (the summed e of thesis 5.2.3: 1 per
sample at zero torque, 0 at the limits) for a demanded body-force profile, sized from a gait
(eq. 1.1/1.2) or read from a CSV. An infeasible stride is explained by its first failure (:func:`first_failure`): the touchdown closest to
feasible (the most leading samples held, then the smallest violation of the next one) and the
constraint the next sample breaks there, from the planner's own halfspace rows.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..envelope import ROW_CONSTRAINTS
from ..errors import StrideplanError
from .common import (
    DEFAULT_VELOCITY,
    FIGURE_HELP,
    add_list_option,
    add_verb,
    check_figure,
    check_size,
    finite_float,
    note,
    print_json,
)

__all__ = ["MAX_SAMPLES", "add_parser", "demand_profile", "first_failure", "run"]

# A 30 kg quadruped galloping: one leg in stance on average, duty factor 0.2, 2.5 strides/s
# (stance 80 ms, thesis 4.1 and 1.2.4). Sized by the impulse balance of eq. 1.1/1.2.
DEFAULT_GAIT = (30.0, 1.0, 0.2, 2.5)


#: Most force samples of a profile unless --max-samples says otherwise (the gait default has 34).
MAX_SAMPLES = 1000


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``plan`` verb."""
    p = add_verb(
        subparsers,
        "plan",
        run,
        help="plan a stride from a table: touchdown, torque profile, margins",
        description="""\
Plan one stride: find the touchdown from which the leg delivers a demanded body-force
profile within its torque limits and friction cone, with the least torque (the largest
effort, the summed e = 1 - (ts/ts_max)^2/2 - (tk/tk_max)^2/2 per sample), and
print the joint torques, the margin of every sample to its envelope and the binding
constraint. The demand is sized from a gait (body mass, legs in stance, duty factor,
stride frequency) on top of the leg's own F_zf along the stride, or read from a CSV.

An infeasible stride is explained by its first failure: the touchdown closest to feasible
(the one holding the most leading samples; among those, the one whose next sample is the
least outside its envelope), that sample, and the constraint it breaks there with the
distance outside [N] (shoulder_torque, knee_torque, contact, friction, load, unreachable).

Exit code 0: feasible; 1: no touchdown can deliver the demand; 2: bad input.""",
    )
    p.add_argument(
        "--table",
        default="front",
        help="'front', 'rear' (the shipped tables) or a .sptable path",
    )
    p.add_argument("--height", type=finite_float, default=0.45, help="shoulder height h [m]")
    p.add_argument(
        "--velocity",
        type=finite_float,
        default=DEFAULT_VELOCITY,
        help="forward speed v [m/s] (default: 5 m/s, the thesis's demand case)",
    )
    add_list_option(
        p,
        "--gait",
        count=4,
        default=list(DEFAULT_GAIT),
        metavar="MASS,LEGS_IN_STANCE,DUTY,FREQ",
        help="size the profile from body mass [kg], mean legs in stance, duty factor "
        "and stride frequency [Hz] (default: 30,1,0.2,2.5)",
    )
    add_list_option(
        p,
        "--drag",
        count=3,
        default=None,
        metavar="RHO,CD,AREA",
        help="add aerodynamic drag: air density [kg/m^3], drag coefficient, frontal area [m^2] "
        "(default: none)",
    )
    p.add_argument(
        "--preload",
        type=finite_float,
        default=20.0,
        help="vertical foot force added to every sample [N], > 0: keeps the foot loaded at "
        "touchdown and lift-off, where the gait's vertical force is zero",
    )
    p.add_argument(
        "--forces",
        type=Path,
        default=None,
        help="CSV of demanded body forces instead of a gait: one row Fx,Fy [N] per sample, "
        "an optional header line 'Fx,Fy' (default: from --gait)",
    )
    p.add_argument(
        "--plot",
        type=Path,
        default=None,
        help=f"save a figure (capability matrix, demand, torques vs limits, leg) {FIGURE_HELP}",
    )
    p.add_argument(
        "--load-limit",
        type=_load_limit,
        default=None,
        metavar="N",
        help="structural load limit on every sample's foot force along the leg [N], or 'front' / "
        "'rear' for the thesis's rated loads (1000 N, 1250 N; docs/structural-load.md) "
        "(default: none)",
    )
    p.add_argument("--json", action="store_true", help="print the plan as JSON on stdout alone")
    p.add_argument(
        "--max-samples",
        type=int,
        default=MAX_SAMPLES,
        help="refuse profiles of more force samples than this",
    )


def _load_limit(text: str) -> float:
    """``--load-limit``: a force [N] > 0, or a leg name for its rated load."""
    from ..envelope import RATED_LOAD_FRONT, RATED_LOAD_REAR

    rated = {"front": RATED_LOAD_FRONT, "rear": RATED_LOAD_REAR}
    if text in rated:
        return rated[text]
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a force [N] or 'front'/'rear', got {text!r}"
        ) from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a finite force > 0 [N], got {text!r}")
    return value


def demand_profile(
    table: Any,
    height: float,
    velocity: float,
    gait: tuple[float, float, float, float],
    drag: tuple[float, float, float] | None = None,
    preload: float = 20.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Foot-force profile sized from a gait, on the table's grid, and its F_zf-relative demand.

    Returns ``(foot_forces, body_forces)``. ``F_zf`` differs between positions, so the demand is
    built for the touchdown in the middle of the candidates' range and the planner then checks
    every touchdown against it (as a controller would with a fixed demand).
    """
    from ..profiles import from_gait

    if not preload > 0:
        raise StrideplanError(
            f"--preload must be > 0 N (got {preload:g}): the gait's vertical force is zero at "
            "touchdown and lift-off, where contact needs a positive foot force"
        )
    mass, legs, duty, freq = gait
    prof = from_gait(mass, legs, duty, freq, speed=velocity, drag=drag, table_dx=table.dx)
    foot = np.array(prof.forces)
    foot[:, 1] += preload
    s = foot.shape[0]
    p = table.n_positions
    if s > p:
        raise StrideplanError(
            f"the gait's stance ({s} samples at dx = {table.dx:.4f} m) is longer than the "
            f"table ({p} positions); lower the duty factor or raise the stride frequency"
        )
    _, valid = table.cells(height)
    ok = np.flatnonzero(valid)
    if ok.size < s:
        raise StrideplanError(f"only {ok.size} reachable positions at h = {height} m")
    k = int(ok[0] + (ok.size - s) // 2)
    return foot, foot + table.f_zf(height, velocity)[k : k + s]


def _print_plan(
    plan: Any,
    table: Any,
    forces: NDArray[np.float64],
    planner: Any,
    load_limit: float | None = None,
) -> None:
    print(f"table   : {table}")
    if load_limit is not None:
        print(f"load    : foot force along the leg <= {load_limit:g} N")
    print(
        f"stride  : h = {plan.height} m, v = {plan.velocity} m/s, {forces.shape[0]} samples "
        f"every {plan.dt * 1e3:.3f} ms ({forces.shape[0] - 1} x {table.dx * 100:.2f} cm)"
    )
    if not plan.feasible:
        print("result  : INFEASIBLE - no touchdown keeps every sample inside its envelope")
        fail = first_failure(plan, forces, planner)
        if fail is not None:
            k, j = fail["touchdown"], fail["sample"]
            held = f"holds samples 0..{j - 1} of {forces.shape[0]}" if j else "holds no sample"
            print(f"closest : touchdown {k} (x = {fail['touchdown_x']:.4f} m) {held}")
            print(
                f"fails   : sample {j} (x = {table.x[k + j]:.4f} m) on {fail['constraint']}, "
                f"{-fail['margin']:.2f} N outside its envelope"
            )
        return
    print(
        f"result  : feasible; touchdown k = {plan.touchdown}, x = {plan.touchdown_x:.4f} m "
        f"(shoulder behind the foot by {-plan.touchdown_x:.4f} m)"
    )
    print(
        f"effort  : {plan.effort:.3f} of {forces.shape[0]} (the summed "
        "e = 1 - (ts/ts_max)^2/2 - (tk/tk_max)^2/2: 1 per sample at zero torque, 0 at the "
        "limits; larger means less torque)"
    )
    if plan.capability is not None:
        n_feasible = sum(
            bool(
                np.all(plan.capability[np.arange(forces.shape[0]) + k, np.arange(forces.shape[0])])
            )
            for k in range(table.n_positions - forces.shape[0] + 1)
        )
        print(
            f"window  : {n_feasible} feasible touchdowns of "
            f"{table.n_positions - forces.shape[0] + 1}"
        )
    print()
    print("   j    x [m]    Fx [N]    Fy [N]   tau_s [Nm]  tau_k [Nm]  margin [N]  binding")
    for j in range(forces.shape[0]):
        x = table.x[plan.touchdown + j]
        ts, tk = plan.torques[j]
        print(
            f"{j:4d} {x:8.4f} {forces[j, 0]:9.2f} {forces[j, 1]:9.2f} {ts:12.3f} {tk:11.3f} "
            f"{plan.margins[j]:11.2f}  {plan.binding[j]}"
        )
    print(
        f"\nlimits  : |tau_s| <= {table.ts_max} N m, |tau_k| <= {table.tk_max} N m, mu = {table.mu}"
    )


def first_failure(plan: Any, forces: NDArray[np.float64], planner: Any) -> dict[str, Any] | None:
    """Why an infeasible plan failed: the touchdown closest to feasible and the constraint its
    first failing sample breaks, or None (a feasible plan, or one planned without a capability
    matrix); ``planner`` is the :class:`strideplan.Planner` that made ``plan``.

    The closest touchdown holds the most leading samples (row run of the capability matrix
    ``R``); among ties, the one whose next sample is least outside its envelope. The constraint
    is the most violated of that sample's halfspace rows (:meth:`Planner.constraints`: the
    planner's own test, height blend, speed terms and load limit), its distance outside [N]
    the negative ``margin``; an unreachable state (rows ``0 <= -1``) is ``"unreachable"``.

    Returns:
        ``{"touchdown", "touchdown_x", "sample", "constraint", "margin"}``.
    """
    cap = plan.capability
    if plan.feasible or cap is None:
        return None
    s = forces.shape[0]
    starts = range(cap.shape[0] - s + 1)
    held = [next((j for j in range(s) if not cap[k + j, j]), s) for k in starts]
    most = max(held)
    best: dict[str, Any] | None = None
    for k in (k for k in starts if held[k] == most):
        a, b = planner.constraints(k, s, height=plan.height, velocity=plan.velocity)
        j = most
        norms = np.linalg.norm(a[j], axis=1)
        if not np.any(norms):
            margin, name = -math.inf, "unreachable"
        else:
            dist = np.where(
                norms > 0, (a[j] @ forces[j] - b[j]) / np.where(norms, norms, 1), -np.inf
            )
            r = int(np.argmax(dist))
            names = (*ROW_CONSTRAINTS, "load")  # a load limit adds the row "load" last
            margin, name = -float(dist[r]), names[r]
        if best is None or margin > best["margin"]:
            x = float(planner.x[k])
            best = {
                "touchdown": k,
                "touchdown_x": x,
                "sample": j,
                "constraint": name,
                "margin": margin,
            }
    return best


def _json_failure(fail: dict[str, Any] | None) -> dict[str, Any] | None:
    """:func:`first_failure` for JSON: an unreachable state's margin (-inf) as null."""
    if fail is None:
        return None
    return {**fail, "margin": fail["margin"] if math.isfinite(fail["margin"]) else None}


def run(args: argparse.Namespace) -> int:
    """Run ``strideplan plan``."""
    from ..planner import Planner
    from ..tabulate import load_table, shipped_table

    plot = check_figure(args.plot)
    path = Path(args.table) if args.table not in ("front", "rear") else shipped_table(args.table)
    table = load_table(path)
    table.check_velocity(args.velocity)  # range errors first: they say what to fix
    table.row_blend(args.height)
    if args.forces is not None:
        from ..profiles import read_forces

        forces = read_forces(args.forces)
    else:
        drag = tuple(args.drag) if args.drag else None
        _mass, _legs, duty, freq = args.gait
        # Samples of the gait's stance: duty / freq seconds at v, every dx.
        stance = duty / freq if freq > 0 and duty > 0 else 0.0
        n = math.ceil(stance * args.velocity / table.dx) + 1 if stance > 0 else 0
        check_size("force samples of the gait's stance", n, args.max_samples, "--max-samples")
        _, forces = demand_profile(
            table, args.height, args.velocity, tuple(args.gait), drag, args.preload
        )
    check_size("force samples", forces.shape[0], args.max_samples, "--max-samples")
    planner = Planner(table, max_samples=max(64, forces.shape[0]), load_limit=args.load_limit)
    plan = planner.plan(forces, height=args.height, velocity=args.velocity)
    if args.json:
        out = {
            "feasible": plan.feasible,
            "touchdown": plan.touchdown,
            "touchdown_x": plan.touchdown_x,
            "effort": plan.effort,
            "dt": plan.dt,
            "height": plan.height,
            "velocity": plan.velocity,
            "load_limit": args.load_limit,
            "forces": forces.tolist(),
            "torques": None if plan.torques is None else plan.torques.tolist(),
            "margins": None if plan.margins is None else plan.margins.tolist(),
            "binding": plan.binding,
            "first_failure": _json_failure(first_failure(plan, forces, planner)),
        }
        print_json(out)
    else:
        _print_plan(plan, table, forces, planner, args.load_limit)
    if plot is not None:
        from ..plot import plot_plan

        plot_plan(table, plan, forces, path=plot)
        note(args, f"figure  : {plot}")
    return 0 if plan.feasible else 1
