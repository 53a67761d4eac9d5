"""A KUKA iiwa that is executed, not teleported: goalbabble learns it in pybullet's physics.

`pip install pybullet`, then

    python examples/pybullet_physics.py [--samples 20000]             # through the pull API
    python examples/pybullet_physics.py --write-config kuka.toml      # a config for the same arm, then
    goalbabble run kuka.toml --robot 'exec:python examples/pybullet_physics.py --serve'

The arm stands on the ground under gravity. A command is a position target for pybullet's joint
motors, which have finite gains and force limits; the simulation steps until the joints have
stopped (or a time limit), and the hand's position is observed where the arm came to rest, which
is not quite where the command asked. A posture that collides with the arm itself or with the
ground is refused: the arm is put back where it was, and nothing is learned. goalbabble's model
(the config) is the same URDF; it sees only commands and observed positions.
"""
import argparse
import json
import os
import sys
import tempfile
import time

import numpy as np
import pybullet as p
import pybullet_data

URDF = os.path.join(pybullet_data.getDataPath(), "kuka_iiwa", "model.urdf")
END_LINK = "lbr_iiwa_link_7"
HAND = 6  # its link index
HZ = 240  # simulation steps per second
SETTLE_S = 2.0  # the most a movement may take to come to rest (simulated seconds)
STILL = 1e-3  # joint speeds below this (rad/s) are at rest
GAIN = 0.1  # the motors' position gain
FORCE_SHARE = 0.5  # the motors' force limit: this share of the URDF's effort limit


class PhysicsArm:
    """The iiwa in pybullet: call it with a posture, get the observed hand position, or None."""

    def __init__(self):
        self.client = p.connect(p.DIRECT)
        c = self.client
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setTimeStep(1.0 / HZ, physicsClientId=c)
        self.ground = p.loadURDF("plane.urdf", physicsClientId=c)
        flags = p.URDF_USE_SELF_COLLISION | p.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
        self.arm = p.loadURDF(URDF, useFixedBase=True, flags=flags, physicsClientId=c)
        info = [p.getJointInfo(self.arm, j, physicsClientId=c) for j in range(p.getNumJoints(self.arm, physicsClientId=c))]
        self.joints = [i[0] for i in info if i[2] == p.JOINT_REVOLUTE]
        self.names = [info[j][1].decode() for j in self.joints]
        self.q_min = [info[j][8] for j in self.joints]
        self.q_max = [info[j][9] for j in self.joints]
        self.forces = [FORCE_SHARE * info[j][10] for j in self.joints]
        self.safe = [0.0] * len(self.joints)
        self.moves = self.refused = self.steps = self.refused_learning = 0
        self.posture_errors = []

    def _state(self):
        s = p.getJointStates(self.arm, self.joints, physicsClientId=self.client)
        return [v[0] for v in s], [v[1] for v in s]

    def _put(self, q):
        for j, v in zip(self.joints, q):
            p.resetJointState(self.arm, j, float(v), 0.0, physicsClientId=self.client)

    def _touches(self):
        c = self.client
        own = [k for k in p.getContactPoints(self.arm, self.arm, physicsClientId=c) if k[8] < -1e-4]
        # The base (link -1) stands on the ground; any other link touching it is a collision.
        ground = [k for k in p.getContactPoints(self.arm, self.ground, physicsClientId=c) if k[3] >= 1 and k[8] < -1e-4]
        return bool(own or ground)

    def __call__(self, q):
        q = np.clip(np.asarray(q, dtype=float), self.q_min, self.q_max)
        self.moves += 1
        c = self.client
        p.setJointMotorControlArray(
            self.arm,
            self.joints,
            p.POSITION_CONTROL,
            targetPositions=q.tolist(),
            forces=self.forces,
            positionGains=[GAIN] * len(self.joints),
            physicsClientId=c,
        )
        for k in range(int(SETTLE_S * HZ)):
            p.stepSimulation(physicsClientId=c)
            self.steps += 1
            if k % 8 == 7:
                if self._touches():
                    # The robot's guard stops it: back to the last safe posture, nothing observed.
                    self.refused += 1
                    self._put(self.safe)
                    return None
                if max(abs(v) for v in self._state()[1]) < STILL:
                    break
        reached, _ = self._state()
        self.safe = reached
        self.posture_errors.append(float(np.max(np.abs(np.subtract(reached, q)))))
        return p.getLinkState(self.arm, HAND, computeForwardKinematics=True, physicsClientId=c)[4]

    def report(self):
        e = np.array(self.posture_errors) if self.posture_errors else np.zeros(1)
        return (
            f"{self.moves} movements ({self.refused} refused: a collision), "
            f"{self.steps / max(self.moves, 1) / HZ:.2f} s simulated each; reached postures off the commanded "
            f"by {1000 * np.median(e):.2f} mrad (median of the largest joint's), {1000 * e.max():.1f} mrad at most"
        )


def write_config(path):
    """goalbabble's config for this URDF, as `goalbabble init` writes it."""
    import goalbabble as gb

    folder = os.path.dirname(os.path.abspath(path))
    with open(path, "w") as f:
        f.write(gb.init_config(f"urdf:{URDF}#{END_LINK}", directory=folder))


def serve(arm):
    """The robot line protocol on stdin/stdout (docs/protocol.md)."""

    def send(m):
        sys.stdout.write(json.dumps(m) + "\n")
        sys.stdout.flush()

    send({"type": "hello", "protocol": "goalbabble-robot", "version": 1, "name": "pybullet-iiwa",
          "joints": arm.names, "q_min": arm.q_min, "q_max": arm.q_max, "n": 3})
    for line in sys.stdin:
        if not line.strip():
            continue
        msg = json.loads(line)
        if msg.get("type") == "bye":
            break
        if msg.get("type") != "execute":
            continue
        x = arm(msg["q"])
        if x is None:
            send({"type": "refused", "id": msg["id"], "reason": "a collision"})
        else:
            send({"type": "observed", "id": msg["id"], "x": list(x)})
    print(f"pybullet-iiwa: {arm.report()}", file=sys.stderr)


def learn(samples):
    """Goal babbling through the pull API, then the test targets executed on the arm."""
    import goalbabble as gb

    folder = tempfile.mkdtemp()
    config = os.path.join(folder, "kuka.toml")
    write_config(config)
    arm = PhysicsArm()
    b = gb.GoalBabbler(config=config)
    start = time.time()
    while b.samples < samples:
        q = b.next_command()
        x = arm(q)
        if x is None:
            b.refused("a collision")
        else:
            b.observe(x)
    wall = time.time() - start
    learning = arm.report()
    # The test targets below may collide too: these are the refusals goalbabble was told of.
    arm.refused_learning = arm.refused
    targets = b.targets("test")
    errors = []
    for q, t in zip(b.inverse(targets), targets):
        x = arm(q)
        if x is not None:
            errors.append(np.linalg.norm(np.subtract(x, t)))
    rmse = 1000 * float(np.sqrt(np.mean(np.square(errors))))
    print(f"{b.samples} samples on pybullet's KUKA iiwa under physics, {b.samples / wall:.0f} samples/s: "
          f"test RMSE on the arm {rmse:.1f} mm ({len(errors)} of {len(targets)} test targets executed)")
    print(f"  learning: {learning}; {b.refusals} refusals, none learned")
    return rmse, b, arm


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=20_000)
    ap.add_argument("--serve", action="store_true", help="speak the robot protocol on stdin/stdout")
    ap.add_argument("--write-config", metavar="FILE", help="write goalbabble's config for this arm")
    args = ap.parse_args()
    if args.write_config:
        write_config(args.write_config)
    elif args.serve:
        serve(PhysicsArm())
    else:
        learn(args.samples)
