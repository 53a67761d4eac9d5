"""pybullet's KUKA iiwa learns its inverse kinematics from goalbabble, driven from Python.

`pip install pybullet`, then `python examples/pybullet_kuka.py`. pybullet computes where the hand
goes (its own forward kinematics, in DIRECT mode); goalbabble sees only commands and positions.
"""
import os
import tempfile

import numpy as np
import pybullet as p
import pybullet_data

import goalbabble as gb

URDF = os.path.join(pybullet_data.getDataPath(), "kuka_iiwa", "model.urdf")
HAND = 6  # the link index of lbr_iiwa_link_7

p.connect(p.DIRECT)
kuka = p.loadURDF(URDF, useFixedBase=True)
joints = [j for j in range(p.getNumJoints(kuka)) if p.getJointInfo(kuka, j)[2] == p.JOINT_REVOLUTE]


def robot(q):
    """Puts the arm at q (rad) and returns where the hand is (m), as pybullet computes it."""
    for j, v in zip(joints, q):
        p.resetJointState(kuka, j, float(v))
    return p.getLinkState(kuka, HAND, computeForwardKinematics=True)[4]


# goalbabble's config for this URDF: workspace, goals, test targets, defaults scaled to the arm.
folder = tempfile.mkdtemp()
config = os.path.join(folder, "kuka.toml")
with open(config, "w") as f:
    f.write(gb.init_config(f"urdf:{URDF}#lbr_iiwa_link_7", directory=folder))

b = gb.GoalBabbler(config=config)
b.babble(robot, 20_000)
targets = b.targets("test")
errors = np.linalg.norm([np.subtract(robot(q), t) for q, t in zip(b.inverse(targets), targets)], axis=1)
print(f"{b.samples} samples on pybullet's KUKA iiwa: test RMSE {1000 * np.sqrt(np.mean(errors**2)):.1f} mm")
p.disconnect()
