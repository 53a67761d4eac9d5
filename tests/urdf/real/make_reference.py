#!/usr/bin/env python3
"""Reference hand positions for tests/urdf_real.rs, computed with pybullet (pip install pybullet).

For each chain: 40 joint vectors drawn uniformly within the file's limits (seed 1), the
followers of <mimic> joints set from their masters, and pybullet's world position of the end
link's frame. Writes one CSV per chain into this folder: a header of the commanded joints' names
and x,y,z, one row per posture. Run from this folder: python3 make_reference.py
"""
import math
import random
import xml.etree.ElementTree as ET

import pybullet as p
import pybullet_data

# The copies here are byte-identical to these files of pybullet_data (which pybullet loads, for
# their meshes).
SOURCES = {
    "panda.urdf": "franka_panda/panda.urdf",
    "kuka_iiwa.urdf": "kuka_iiwa/model.urdf",
    "xarm6_with_gripper.urdf": "xarm/xarm6_with_gripper.urdf",
}
CHAINS = [
    ("panda.urdf", "panda_grasptarget"),
    ("panda.urdf", "panda_leftfinger"),
    ("kuka_iiwa.urdf", "lbr_iiwa_link_7"),
    ("xarm6_with_gripper.urdf", "link6"),
    ("xarm6_with_gripper.urdf", "left_finger"),
]


def chain_joints(root, end):
    """The joints from the root link to `end`, root first."""
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}
    out, link = [], end
    while link in by_child:
        j = by_child[link]
        out.append(j)
        link = j.find("parent").get("link")
    return out[::-1]


def main():
    p.connect(p.DIRECT)
    for urdf, end in CHAINS:
        root = ET.parse(urdf).getroot()
        joints = chain_joints(root, end)
        mimic = {}
        commanded = []
        for j in joints:
            if j.get("type") == "fixed":
                continue
            m = j.find("mimic")
            if m is not None:
                mimic[j.get("name")] = (m.get("joint"), float(m.get("multiplier", 1)), float(m.get("offset", 0)))
            else:
                commanded.append(j)
        source = pybullet_data.getDataPath() + "/" + SOURCES[urdf]
        assert open(source, "rb").read() == open(urdf, "rb").read(), urdf + " differs from " + source
        robot = p.loadURDF(source, useFixedBase=True)
        index = {p.getJointInfo(robot, i)[1].decode(): i for i in range(p.getNumJoints(robot))}
        link = {p.getJointInfo(robot, i)[12].decode(): i for i in range(p.getNumJoints(robot))}
        rng = random.Random(1)
        rows = []
        for _ in range(40):
            q = {}
            for j in commanded:
                if j.get("type") == "continuous":
                    lo, hi = -math.pi, math.pi
                else:
                    lim = j.find("limit")
                    lo, hi = float(lim.get("lower")), float(lim.get("upper"))
                q[j.get("name")] = rng.uniform(lo, hi)
            values = dict(q)
            for name, (master, mult, off) in mimic.items():
                values[name] = mult * values[master] + off
            for name, v in values.items():
                p.resetJointState(robot, index[name], v)
            x = p.getLinkState(robot, link[end], computeForwardKinematics=True)[4]
            rows.append([q[j.get("name")] for j in commanded] + list(x))
        header = [j.get("name") for j in commanded] + ["x", "y", "z"]
        name = "%s__%s.csv" % (urdf[: -len(".urdf")], end)
        with open(name, "w") as f:
            f.write("# %s to %s, by pybullet %s (make_reference.py)\n" % (urdf, end, p.getAPIVersion()))
            f.write(",".join(header) + "\n")
            for r in rows:
                f.write(",".join(repr(v) for v in r) + "\n")
        p.removeBody(robot)


if __name__ == "__main__":
    main()
