"""Closed loop: the stride planner inside a running robot's controller, in MuJoCo.

The sagittal half of the thesis's quadruped (:mod:`.robot`: one front and one rear leg on a
trunk, generated from :class:`strideplan.Leg`), its drives (:mod:`.motors`: the supply's torque
interval at each joint rate, winding temperatures), a planar single-rigid-body force MPC
(:mod:`.srb_mpc`) and the controller (:mod:`.gait`, :mod:`.swing`, :mod:`.controller`) in three
variants that differ only in the MPC's force rows, the touchdown and the stance torques:
``"box"`` (friction pyramid and load box, Raibert touchdown, massless-leg torques), ``"sdfe"``
(strideplan's halfspaces, the planner's touchdown, the SDFE's torque map) and
``"sdfe-raibert"`` (the halfspaces with the Raibert touchdown). :func:`simulate` runs one of them
(:mod:`.loop`); ``strideplan simulate`` is its command line.
"""

from __future__ import annotations

from .controller import CONTROLLERS, StrideController
from .loop import SimResult, simulate
from .motors import MotorBank
from .robot import Robot, RobotSpec, robot_mjcf
from .srb_mpc import MpcSolution, MpcWeights, SrbMpc

__all__ = [
    "CONTROLLERS",
    "MotorBank",
    "MpcSolution",
    "MpcWeights",
    "Robot",
    "RobotSpec",
    "SimResult",
    "SrbMpc",
    "StrideController",
    "robot_mjcf",
    "simulate",
]
