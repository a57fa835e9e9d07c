"""Pinocchio models equivalent to strideplan chains: the independent reference for the dynamics.

Pinocchio (``pin`` on PyPI) computes rigid-body dynamics with spatial algebra (CRBA, RNEA), a method
that shares nothing with the thesis's screw-theory influence coefficients used by strideplan.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from strideplan.chain import Chain


def pin_model(chain: Chain) -> tuple[pin.Model, list[int]]:
    """A planar pinocchio model of ``chain`` (joints about / along axes in the x-y plane).

    Returns the model and the frame id of each link's distal point.
    """
    model = pin.Model()
    model.gravity.linear = np.array([0.0, -chain.gravity, 0.0])
    parent = 0
    placement = pin.SE3.Identity()
    tips = []
    for k, kind in enumerate(chain.kinds):
        if kind == "revolute":
            jm = pin.JointModelRZ()
            place = placement
            body_rot = np.eye(3)
        else:
            rot = pin.utils.rotate("z", chain.axis_angle[k])
            jm = pin.JointModelPX()
            place = placement * pin.SE3(rot, np.zeros(3))
            body_rot = rot.T  # the link keeps the previous link's direction
        jid = model.addJoint(parent, jm, place, f"joint{k}")
        com = body_rot @ np.array([chain.com[k], 0.0, 0.0])
        rot_inertia = np.diag([1e-12, 1e-12, chain.inertia[k]])
        model.appendBodyToJoint(
            jid,
            pin.Inertia(chain.mass[k], com, body_rot @ rot_inertia @ body_rot.T),
            pin.SE3.Identity(),
        )
        tip = pin.SE3(body_rot, body_rot @ np.array([chain.length[k], 0.0, 0.0]))
        tips.append(model.addFrame(pin.Frame(f"tip{k}", jid, tip, pin.FrameType.OP_FRAME)))
        parent = jid
        placement = tip
    model.armature = np.asarray(chain.armature, dtype=float)
    return model, tips


def pin_inverse_dynamics(
    model: pin.Model,
    tip_frame: int,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    foot_force: np.ndarray,
) -> np.ndarray:
    """RNEA with a world-frame force applied at a frame's origin (armature included)."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    frame = model.frames[tip_frame]
    jid = frame.parentJoint
    # External force in the joint's local frame, applied at the frame origin.
    o_m_j = data.oMi[jid]
    p_world = data.oMf[tip_frame].translation
    f_world = pin.Force(np.array([foot_force[0], foot_force[1], 0.0]), np.zeros(3))
    # Move the force to act at p_world: world force at origin with moment p x f.
    f_at_origin = pin.Force(f_world.linear, np.cross(p_world, f_world.linear))
    f_local = o_m_j.actInv(f_at_origin)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    fext[jid] = f_local
    tau = pin.rnea(model, data, q, qd, qdd, fext)
    return np.asarray(tau)  # pinocchio 3 RNEA includes the armature
