"""``strideplan validate``: plan a stride from a table, verify it (thesis 5.2.4), check it in MuJoCo.

The demanded body force is ``F_j = F_zf(x_{c+j}) + foot_j`` with the foot-force profile
``foot_y = preload + 4 P tau (1 - tau)`` (parabolic, peak ``P``) and
``foot_x = A c(tau)``, ``c = -6 tau (1 - tau)(1 - 2 tau)`` (the cubic: braking then propulsion),
``tau = j / (s - 1)``, on the stride ``x_c .. x_{c+s-1}`` centred on ``x = 0`` (or starting at
``--reference``). The default cubic amplitude ``A = (2/3) P L / (2 h)`` (``L`` the stance length)
keeps the foot force close to the shoulder-foot line, where the shoulder needs little torque.

Steps: the C++ planner picks the touchdown; :func:`strideplan.verify.verify_plan` recomputes the
torques by inverse dynamics (and refines the time step with ``--refine``); MuJoCo
(:func:`strideplan.mujoco_model.validate_in_mujoco`) applies the torques to the leg with the foot
pinned and the shoulder driven along the stride line, and the measured body and foot forces are
printed sample by sample. ``--touchdown K`` forces a touchdown (the torques then come from the
inverse dynamics, even if the stride is infeasible) to see a predicted violation.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._extras import require_extra
from ..envelope import sdfe_points
from ..leg import Leg
from .common import DEFAULT_VELOCITY, add_verb, fail, finite_float, json_safe, print_json

__all__ = ["COLUMNS", "add_parser", "run", "stride_demand"]

#: The columns of the MuJoCo table, explained under it (and in ``--help``).
COLUMNS = """columns: j sample; t time since touchdown [s]; x shoulder position relative to the foot [m];
  tau_s, tau_k shoulder and knee torques applied [N m]; Fd_x, Fd_y demanded body force [N];
  Fm_x, Fm_y body force measured in MuJoCo [N]; err % |Fm - Fd| as a percentage of the
  demand's peak; Fg_x, Fg_y ground force on the foot [N]; |Fx|/Fy its friction ratio
  (inside the friction cone while <= mu)"""


def stride_demand(
    leg: Leg,
    x: NDArray[np.float64],
    height: float,
    velocity: float,
    *,
    peak: float,
    fore_aft: float | None = None,
    preload: float = 20.0,
) -> NDArray[np.float64]:
    """Demanded body forces (s, 2) on the stride at positions ``x`` (module docstring).

    Args:
        leg: the leg (for ``F_zf``).
        x: (s,) shoulder positions of the reference stride [m].
        height, velocity: shoulder height [m] and speed [m/s].
        peak: peak of the parabolic vertical foot force [N].
        fore_aft: cubic amplitude ``A`` [N]; None: ``(2/3) peak L / (2 h)``.
        preload: constant vertical foot force added to the parabola [N] (keeps contact at the
            first and last samples).
    """
    x = np.asarray(x, dtype=float)
    s = x.size
    tau = np.linspace(0.0, 1.0, s)
    length = float(x[-1] - x[0])
    amp = (2.0 / 3.0) * peak * length / (2.0 * height) if fore_aft is None else float(fore_aft)
    cubic = -6.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
    foot = np.stack([amp * cubic, preload + 4.0 * peak * tau * (1.0 - tau)], axis=1)
    return np.asarray(sdfe_points(leg, x, height, velocity)["F_zf"] + foot)


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``validate`` verb."""
    p = add_verb(
        subparsers,
        "validate",
        run,
        help="plan a stride, verify it by inverse dynamics and check it in MuJoCo",
        description="""\
Plan a stride from a table, then check the plan twice: the joint torques recomputed by
inverse dynamics from the leg's model (on a time step --refine times finer), and the
stride simulated in MuJoCo (the torques applied, the foot pinned, the shoulder driven
along the stride line), its body and foot forces printed sample by sample against the
demand. The demand is the leg's F_zf along a reference stride plus a foot force: a
parabola of peak --peak [N] on top of --preload [N] (vertical) and a braking-then-
propelling cubic of amplitude --fore-aft [N] (fore-aft).

--touchdown K plans from a given touchdown instead (torques from the inverse dynamics,
even when the stride is infeasible) to see a predicted violation in the simulation.
The MuJoCo check needs the validate extra (pip install ".[validate]") unless --no-mujoco.

Exit code 0: feasible and validated (force error <= 1 %, foot inside its friction cone);
1: infeasible or a check failed; 2: bad input.

"""
        + COLUMNS,
    )
    p.add_argument("--table", default=None, help="a .sptable (default: the shipped front leg)")
    p.add_argument("--height", type=finite_float, default=0.45, help="shoulder height [m]")
    p.add_argument(
        "--velocity",
        type=finite_float,
        default=DEFAULT_VELOCITY,
        help="forward speed [m/s] (default: 5 m/s, the thesis's demand case)",
    )
    p.add_argument("--samples", type=int, default=15, help="force samples s of the stride")
    p.add_argument("--peak", type=finite_float, default=600.0, help="peak vertical foot force [N]")
    p.add_argument(
        "--fore-aft",
        type=finite_float,
        default=None,
        help="fore-aft cubic amplitude [N] (default: keeps the foot force along the leg)",
    )
    p.add_argument(
        "--preload",
        type=finite_float,
        default=20.0,
        help="vertical foot force added to every sample [N]",
    )
    p.add_argument(
        "--reference",
        type=int,
        default=None,
        help="table index of the reference stride's first position (default: centred)",
    )
    p.add_argument(
        "--touchdown",
        type=int,
        default=None,
        help="plan from this touchdown index (torques from the inverse dynamics; default: the "
        "planner's choice)",
    )
    p.add_argument(
        "--refine", type=int, default=4, help="time-step refinement of the inverse dynamics, >= 1"
    )
    p.add_argument("--timestep", type=finite_float, default=1e-5, help="MuJoCo time step [s], > 0")
    p.add_argument("--no-mujoco", action="store_true", help="skip the MuJoCo simulation")
    p.add_argument(
        "--json",
        action="store_true",
        help="print the demand, the plan and both checks as JSON on stdout alone",
    )


def _load_table(path: str | None) -> Any:
    from ..tabulate import load_table

    if path is not None:
        return load_table(path)
    from ..tabulate import shipped_table

    return load_table(shipped_table("front"))


def run(args: argparse.Namespace) -> int:
    """Run ``strideplan validate``; returns 0 when the plan is feasible and validated, else 1."""
    from ..planner import Planner
    from ..verify import stride_torques, verify_plan

    if not (math.isfinite(args.timestep) and 0 < args.timestep <= 1e-3):
        return fail(f"--timestep must be in (0, 1e-3] s, got {args.timestep:g}", "validate")
    if args.refine < 1:
        return fail(f"--refine must be >= 1, got {args.refine}", "validate")
    if not args.no_mujoco:
        require_extra("validate", "mujoco", needed_by="the MuJoCo check (--no-mujoco skips it)")
    table = _load_table(args.table)
    leg = table.leg
    x = np.asarray(table.x)
    s = int(args.samples)
    h = float(args.height)
    v = float(args.velocity)
    if not 2 <= s <= x.size:
        return fail(f"--samples must be in [2, {x.size}]", "validate")
    c = (x.size - s) // 2 if args.reference is None else int(args.reference)
    if not 0 <= c <= x.size - s:
        return fail(f"--reference must be in [0, {x.size - s}]", "validate")
    if args.touchdown is not None and not 0 <= args.touchdown <= x.size - s:
        return fail(f"--touchdown must be in [0, {x.size - s}]", "validate")
    forces = stride_demand(
        leg, x[c : c + s], h, v, peak=args.peak, fore_aft=args.fore_aft, preload=args.preload
    )
    planner = Planner(table, max_samples=max(64, s))
    plan = planner.plan(forces, height=h, velocity=v)

    def say(text: str) -> None:  # the text report; under --json, stdout holds the JSON alone
        if not args.json:
            print(text)

    report: dict[str, Any] = {
        "leg": leg.name,
        "height": h,
        "velocity": v,
        "samples": s,
        "dt": plan.dt,
        "forces": forces.tolist(),
        "planner": {
            "feasible": plan.feasible,
            "touchdown": plan.touchdown,
            "touchdown_x": plan.touchdown_x,
            "effort": plan.effort,
        },
    }
    say(f"{leg.name} leg, h = {h} m, v = {v} m/s, {s} samples, dt = {plan.dt * 1e3:.3f} ms")
    ok = plan.feasible
    target: Any = plan
    if args.touchdown is not None:
        k = int(args.touchdown)
        target = stride_torques(leg, forces, h, v, float(x[k]), float(table.dx))
        ok = target.feasible
        report["forced"] = {
            "touchdown": k,
            "touchdown_x": float(x[k]),
            "inside": target.inside.tolist(),
            "margins": target.margins.tolist(),
            "binding": list(target.binding),
        }
        say(
            f"planner: feasible = {plan.feasible}, touchdown = {plan.touchdown}; "
            f"forced touchdown {k} (x = {x[k]:+.4f} m): inside SDFE = {target.feasible}"
        )
        for j in np.flatnonzero(~target.inside):
            say(
                f"  sample {j}: outside the SDFE, binding {target.binding[j]}, "
                f"margin {target.margins[j]:.2f} N"
            )
    elif not plan.feasible:
        say("planner: no feasible touchdown for this demand (use --touchdown K to force one)")
        return _done(args, report, ok=False)
    else:
        say(
            f"planner: touchdown {plan.touchdown} (x = {plan.touchdown_x:+.4f} m), "
            f"effort {plan.effort:.3f}"
        )
        ver = verify_plan(leg, plan, forces, h, v, refine=args.refine, interpolate="foot")
        report["verification"] = {
            "feasible": bool(ver.feasible),
            "max_abs_error": float(ver.abs_error.max()),
            "max_rel_error": float(ver.rel_error.max()),
            "min_margin": float(ver.margins.min()),
            "margins": ver.margins.tolist(),
            "binding": list(ver.binding),
        }
        say(ver.summary())
        ok = ok and ver.feasible
    if args.no_mujoco:
        return _done(args, report, ok=ok)
    from ..mujoco_model import validate_in_mujoco

    val = validate_in_mujoco(leg, target, forces, h, v, timestep=args.timestep)
    report["mujoco"] = {
        "steps": val.steps,
        "timestep": val.timestep,
        "max_error_pct": val.max_error_pct,
        "max_friction_ratio": val.max_friction_ratio,
        "mu": val.mu,
        "foot_drift": val.foot_drift,
        "t": val.t.tolist(),
        "torques": val.torques.tolist(),
        "body_force": val.body_force.tolist(),
        "foot_force": val.foot_force.tolist(),
        "error_pct": val.error_pct.tolist(),
        "in_cone": val.in_cone.tolist(),
    }
    say(f"MuJoCo ({val.steps} steps of {val.timestep:.3e} s):")
    say(val.table())
    say(COLUMNS)
    if args.touchdown is None:
        if h not in set(np.asarray(table.heights).tolist()):
            say("note: h lies between table rows, where the table's envelope is interpolated")
        ok = ok and val.max_error_pct <= 1.0 and bool(np.all(val.in_cone))
    return _done(args, report, ok=ok)


def _done(args: argparse.Namespace, report: dict[str, Any], *, ok: bool) -> int:
    """Print the JSON report under ``--json``; the exit code: 0 validated, 1 not."""
    if args.json:
        print_json(json_safe({**report, "validated": ok}))
    return 0 if ok else 1
