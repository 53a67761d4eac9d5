"""An arm executed, not teleported: pybullet's KUKA iiwa under gravity, with finite motor gains and
force limits, settling, and collisions refused (python/examples/pybullet_physics.py), learned
through the pull API and through the robot protocol. pybullet comes from PyPI (tools/test
installs it); without it these tests fail, they are not skipped."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

import goalbabble as gb

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python" / "examples"))
import pybullet_physics as physics  # noqa: E402  (needs pybullet)


def test_the_physics_arm_moves_settles_and_refuses_collisions():
    arm = physics.PhysicsArm()
    x = arm([0.3, 0.5, 0.0, -1.0, 0.0, 0.8, 0.0])
    assert x is not None and np.all(np.isfinite(x))
    assert arm.posture_errors[-1] < 0.01, "it settles near the command"
    # Folded onto itself: the elbow drives the forearm into the upper arm, or the hand into the ground.
    refused_before = arm.refused
    out = arm([0.0, 2.0, 0.0, 2.0, 0.0, 2.0, 0.0])
    assert out is None and arm.refused == refused_before + 1
    # And it is back where it was.
    np.testing.assert_allclose(arm._state()[0], arm.safe, atol=1e-9)


def test_learning_under_physics_through_the_pull_api():
    rmse, b, arm = physics.learn(3000)
    # Measured 5.2 mm after 2 000 samples, 3.5 mm after 20 000 (docs/python.md, "Examples").
    assert rmse < 20.0, rmse
    assert b.samples == 3000
    assert b.refusals == arm.refused_learning > 0, "every collision is refused and counted, none learned"
    assert np.median(arm.posture_errors) < 1e-3


def test_learning_under_physics_through_the_protocol(tmp_path):
    exe = REPO / "target" / "release" / "goalbabble"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-q"], cwd=REPO, check=True)
    config = tmp_path / "kuka.toml"
    physics.write_config(str(config))
    robot = f"exec:{sys.executable} {REPO / 'python' / 'examples' / 'pybullet_physics.py'} --serve"
    out = tmp_path / "run"
    subprocess.run(
        [str(exe), "run", str(config), "--set", "schedule.epochs=20", "--robot", robot,
         "--out", str(out), "--no-plots", "-q"],
        check=True,
    )
    s = json.loads((out / "summary.json").read_text())
    assert s["samples"] == 2000 and s["refused"] > 0
    # Measured on the arm itself: the learned inverse executed under physics.
    assert s["robot"]["test"]["targets"] >= 95
    assert 1e3 * s["robot"]["test"]["rmse_m"] < 25.0, s["robot"]
    assert s["robot"]["eval_share"] < 0.12
