"""goalbabble from Python: the same learning as the CLI, bad input refused without losing what
was learned, files and pickles, runs and Ctrl-C."""

import json
import math
import os
import pickle
import subprocess
import threading
import warnings
import _thread
from pathlib import Path

import numpy as np
import pytest

import goalbabble as gb

REPO = Path(__file__).resolve().parents[2]


def cli():
    """The goalbabble binary of this checkout (built by cargo if needed)."""
    exe = REPO / "target" / "release" / "goalbabble"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-q"], cwd=REPO, check=True)
    return exe


class PlanarArm:
    """The config's planar arm in plain Python, summed in the order goalbabble's own model sums."""

    def __init__(self, body):
        m = body["joints"]
        ll = body["link_length"]
        self.links = list(ll) if isinstance(ll, list) else [ll] * m
        self.base = body["base_angle"]

    def __call__(self, q):
        px = py = 0.0
        phi = self.base
        for l, qi in zip(self.links, q):
            phi += float(qi)
            px += l * math.cos(phi)
            py += l * math.sin(phi)
        return [px, py]


def test_a_python_driven_run_writes_the_clis_model(tmp_path):
    b = gb.GoalBabbler("planar10", schedule__epochs=20)
    arm = PlanarArm(b.config["body"])
    while b.epochs < 20:
        b.step(arm)
    assert b.samples == 2000
    b.save(tmp_path / "py.json")
    subprocess.run(
        [cli(), "run", "--preset", "planar10", "--set", "schedule.epochs=20", "--out", "cli", "-q"],
        cwd=tmp_path,
        check=True,
    )
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli" / "model.json").read_bytes()


def trained(epochs=10, **fields):
    b = gb.GoalBabbler("planar10", schedule__epochs=epochs, **fields)
    arm = PlanarArm(b.config["body"])
    b.babble(arm, epochs * 100)
    return b, arm


def test_inverse_of_an_array_is_the_inverse_of_each_row():
    b, arm = trained()
    x = b.targets("test")
    assert x.shape == (100, 2)
    q = b.inverse(x)
    assert q.shape == (100, 10)
    for row, qr in zip(x, q):
        np.testing.assert_array_equal(b.inverse(row), qr)
    # Lists and integer arrays are taken too; the answers reach the targets.
    np.testing.assert_array_equal(b.inverse(list(x[0])), q[0])
    errors = [np.hypot(*(np.array(arm(qr)) - t)) for t, qr in zip(x, q)]
    assert np.sqrt(np.mean(np.square(errors))) < 0.05


def test_bad_input_raises_and_loses_nothing():
    b, arm = trained(epochs=3)
    before = (b.samples, b.inverse([0.2, 0.5]).tolist())
    pending = b.next_command()
    cases = [
        ([0.1, 0.2, 0.3], "should have 2 coordinates, but has 3"),
        ([0.1, float("nan")], "coordinate 1 of the observed position is NaN"),
        ([[0.1, 0.2]], "1-D"),
        (["a", "b"], "dtype"),
        ([1 + 2j, 0.0], "dtype"),
    ]
    for x, message in cases:
        with pytest.raises(gb.InputError, match=message):
            b.observe(x)
    with pytest.raises(ValueError, match="finite"):
        b.inverse([[0.1, 0.2], [np.inf, 0.0]])
    with pytest.raises(gb.InputError, match="2 values per target"):
        b.inverse(np.zeros((4, 3)))
    with pytest.raises(TypeError):
        b.inverse("far away")

    def broken_robot(q):
        raise ConnectionError("the arm's controller went away")

    with pytest.raises(ConnectionError):
        b.step(broken_robot)
    with pytest.raises(gb.InputError, match="should have 2 coordinates"):
        b.step(lambda q: [0.0])
    assert (b.samples, b.inverse([0.2, 0.5]).tolist()) == before
    np.testing.assert_array_equal(b.next_command(), pending)
    b.step(arm)
    assert b.samples == before[0] + 1


def test_config_errors_are_the_clis():
    with pytest.raises(gb.ConfigError, match="unknown field `etaa`"):
        gb.GoalBabbler("planar10", llm__etaa=0.5)
    with pytest.raises(ValueError, match="llm.radius should be finite and > 0, but is -1"):
        gb.GoalBabbler("planar10", overrides={"llm": {"radius": -1.0}})
    with pytest.raises(gb.ConfigError, match="unknown preset"):
        gb.GoalBabbler("planar11")
    with pytest.raises(gb.ConfigError):
        gb.GoalBabbler(config="/nonexistent/arm.toml")
    with pytest.raises(gb.ConfigError, match="schedule.epochs"):
        gb.run("planar10", schedule__epochs=0)
    assert issubclass(gb.ConfigError, gb.Error) and issubclass(gb.FileError, OSError)


def test_refusals_are_counted_not_learned():
    b, arm = trained(epochs=1)
    n = b.samples
    b.next_command()
    b.refused("collision")
    b.next_command()
    b.failed("timeout")
    assert b.samples == n and b.refusals == 2
    # The 100th refusal in a row stops the run.
    for _ in range(97):
        b.next_command()
        b.refused("collision")
    b.next_command()
    with pytest.raises(gb.RobotError, match="collision ahead"):
        b.refused("collision ahead")
    b.step(arm)
    assert b.samples == n + 1


def test_save_load_and_pickle_round_trips(tmp_path):
    b, arm = trained(epochs=5)
    b.save(tmp_path / "model.json")
    model = gb.load(tmp_path / "model.json")
    x = b.targets("train")[:10]
    # The model answers as the babbler does: clipped to the joint limits.
    with warnings.catch_warnings():  # after 5 epochs some targets are still outside
        warnings.simplefilter("ignore", RuntimeWarning)
        np.testing.assert_array_equal(model.inverse(x), b.inverse(x))
    assert model.joints == [f"q{j}" for j in range(1, model.m + 1)]
    # A target far outside what it learned: clipped, and a warning says so.
    with pytest.warns(RuntimeWarning, match="1 of 1 targets are outside the region the model learned"):
        far = model.inverse(np.full(model.n, 1e300))
    assert np.all(np.abs(far) <= math.pi / 2)
    with pytest.raises(gb.FileError):
        gb.load(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text('{"format": "something-else"}')
    with pytest.raises(gb.FileError, match="not a goalbabble model"):
        gb.load(tmp_path / "bad.json")
    copy = pickle.loads(pickle.dumps(b))
    for _ in range(250):
        b.step(arm)
        copy.step(arm)
    b.save(tmp_path / "a.json")
    copy.save(tmp_path / "b.json")
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()
    assert copy.samples == b.samples == 750


def test_inverse_from_needs_an_oarbf_and_answers_with_one():
    b, _ = trained(epochs=1)
    with pytest.raises(gb.InputError, match="OARBF"):
        b.inverse_from([0.2, 0.5], np.zeros(10))
    agb = gb.GoalBabbler("planar10-agb-paper", schedule__epochs=4, phase=[])
    arm = PlanarArm(agb.config["body"])
    agb.babble(arm, 400)
    home = np.array(agb.config["home"]["q"] if isinstance(agb.config["home"]["q"], list) else [agb.config["home"]["q"]] * 10)
    out = agb.inverse_from([0.0, 0.6], home)
    assert out["q"].shape == (10,) and out["iterations"] >= 1
    assert np.isfinite(out["residual"]) and out["residual"] >= 0.0


def test_run_returns_the_results_as_python_objects(tmp_path):
    res = gb.run("planar10", schedule__epochs=10, out=tmp_path / "r")
    s, epochs = res["summary"], res["epochs"]
    assert s["samples"] == 1000 and s["kind"] == "run"
    assert len(epochs) == 11 and epochs[-1]["samples"] == 1000
    assert set(epochs[0]) >= {"epoch", "samples", "val_rmse_m"}
    assert (tmp_path / "r" / "model.json").exists()
    with pytest.raises(gb.FileError, match="holds"):
        gb.run("planar10", schedule__epochs=2, out=tmp_path / "r")
    gb.run("planar10", schedule__epochs=2, out=tmp_path / "r", force=True)
    reps = gb.run("planar10", schedule__epochs=2, reps=2, seed=5, out=tmp_path / "reps")
    assert [r["summary"]["repetition"] for r in reps] == [0, 1]
    assert (tmp_path / "reps" / "rep-001" / "model.json").exists()
    assert (tmp_path / "reps" / "reps.csv").exists()
    x = gb.fk("planar10", np.zeros((3, 10)))
    np.testing.assert_allclose(x, [[0.0, 1.0]] * 3, atol=1e-12)
    rows = gb.table1(["random"], reps=1, schedule__epochs=5)
    assert len(rows) == 1 and rows[0]["method"] == "random"


def test_ctrl_c_during_a_run_stops_it_and_keeps_what_was_learned(tmp_path):
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    with pytest.raises(KeyboardInterrupt, match="what was learned is kept"):
        gb.run("planar10", schedule__epochs=1_000_000, out=tmp_path / "long")
    timer.cancel()
    kept = gb.load(tmp_path / "long" / "model.json")
    assert kept.m == 10
    summary = (tmp_path / "long" / "summary.json").read_text()
    assert '"samples": ' in summary and '"samples": 0,' not in summary


def test_init_config_makes_a_config_that_runs(tmp_path):
    text = gb.init_config("baxter-left", directory=tmp_path)
    (tmp_path / "baxter.toml").write_text(text)
    b = gb.GoalBabbler(config=tmp_path / "baxter.toml", schedule__epochs=2)
    assert (b.n, b.m) == (3, 7)
    x = gb.fk("baxter-left", np.zeros(7))
    b.babble(lambda q: gb.fk("baxter-left", q), 200)
    assert b.samples == 200 and b.inverse(x).shape == (7,)
    with pytest.raises(gb.ConfigError, match="urdf"):
        gb.init_config("urdf:/nonexistent.urdf#hand")


def test_init_config_agb_writes_two_homes_on_different_branches(tmp_path):
    urdf = Path(__file__).resolve().parents[2] / "tests" / "urdf" / "wall3.urdf"
    text = gb.init_config(f"urdf:{urdf}#tool", agb=True, directory=tmp_path)
    homes = [line for line in text.splitlines() if line.startswith("q_home = ")]
    assert len(homes) == 2 and "restart_selector = true" in text
    first, second = ([float(v) for v in h[len("q_home = [") : -1].split(",")] for h in homes)
    assert first[1] * second[1] < 0, "the elbow flipped"
    with pytest.raises(gb.ConfigError, match="--second-home has 2 values"):
        gb.init_config(f"urdf:{urdf}#tool", second_home=[0.1, 0.2], directory=tmp_path)


def test_evaluate_on_a_robot_reports_its_accuracy_with_the_noise_removed():
    b = gb.GoalBabbler(preset="planar10", seed=3)
    arm = PlanarArm(b.config["body"])
    b.babble(arm, 3000)
    rng = np.random.default_rng(5)

    def noisy(q):
        return np.add(arm(q), rng.normal(0.0, 0.003, 2))

    r = b.evaluate(noisy)
    targets = b.targets("test")
    truth = np.sqrt(np.mean([np.sum(np.square(np.subtract(arm(q), t))) for q, t in zip(b.inverse(targets), targets)]))
    assert abs(r["rmse_m"] - truth) < 0.15 * truth, (r, truth)
    assert r["observed_rmse_m"] > r["rmse_m"]
    assert abs(r["noise_sigma_m"] - 0.003) < 0.0005, r
    assert r["targets"] == len(targets) and r["movements"] == len(targets) + 1 and r["lost"] == 0
    assert b.samples == 3000, "nothing is learned"
    with pytest.raises(gb.RobotError, match="none of the 100 targets could be observed"):
        b.evaluate(lambda q: None)

    def broken(q):
        raise ValueError("the camera is unplugged")

    with pytest.raises(ValueError, match="the camera is unplugged"):
        b.evaluate(broken)
    with pytest.raises(gb.InputError, match="which should be train, test or goals"):
        b.evaluate(arm, "validation")


def test_the_docs_babbler_lines_run():
    # docs/python.md, "The babbler": overrides as a dict and as keywords.
    docs = (Path(__file__).resolve().parents[2] / "docs" / "python.md").read_text()
    line = next(l for l in docs.splitlines() if "# overrides" in l)
    b = eval(line.split("=", 1)[1].split("#")[0].strip(), {"gb": gb})
    assert isinstance(b, gb.GoalBabbler)


def test_a_babbler_from_arrays_learns_without_a_config():
    # A 2-link planar arm in plain Python, as the Rust builder's example.
    def fk(q):
        a = np.cumsum(q)
        return np.array([0.3 * np.cos(a).sum(), 0.3 * np.sin(a).sum()])

    q_home = np.array([0.3, 0.6])
    goals = np.array([[0.45, 0.2], [0.3, 0.4], [0.5, 0.05], [0.2, 0.45]])
    b = gb.GoalBabbler.from_arrays(([-2.0, -2.0], [2.0, 2.0]), (q_home, fk(q_home)), goals, seed=7, size=0.6)
    assert (b.n, b.m, b.name) == (2, 2, "from arrays")
    b.babble(fk, 3000)
    errors = [np.linalg.norm(fk(b.inverse(g)) - g) for g in goals]
    assert max(errors) < 0.01, errors
    copy = pickle.loads(pickle.dumps(b))
    assert np.array_equal(copy.inverse(goals[0]), b.inverse(goals[0]))
    with pytest.raises(gb.InputError, match="built from arrays"):
        b.targets("train")
    with pytest.raises(gb.InputError, match="goals should have 2 columns"):
        gb.GoalBabbler.from_arrays(([-2.0, -2.0], [2.0, 2.0]), (q_home, fk(q_home)), np.zeros((3, 3)))
    with pytest.raises(gb.InputError, match="limits"):
        gb.GoalBabbler.from_arrays(([-2.0, np.nan], [2.0, 2.0]), (q_home, fk(q_home)), goals)


def test_a_babbler_moves_between_threads():
    b, arm = trained(epochs=5)
    before = b.samples
    done = []

    def learn():
        b.babble(arm, 200)
        done.append(b.samples)

    t = threading.Thread(target=learn)
    t.start()
    t.join()
    assert done == [before + 200]
    assert b.inverse(np.array([0.2, 0.5])).shape == (10,)


def test_inputs_that_are_not_numbers_counts_or_its_own_pickles_are_refused():
    b, arm = trained(epochs=1)
    b.next_command()
    # Flags and bytes are not positions.
    for bad in (np.array([True, False]), np.array([1, 2], dtype=np.uint8)):
        with pytest.raises(gb.InputError, match=f"dtype is {bad.dtype}"):
            b.observe(bad)
    for samples in (-5, 10.5, "10", True):
        with pytest.raises(gb.InputError, match="samples should be a whole number >= 0"):
            b.babble(arm, samples)
    with pytest.raises(gb.InputError, match="seed should be a whole number >= 0, but is -5"):
        gb.GoalBabbler("planar10", seed=-5)
    with pytest.raises(gb.InputError, match="reps should be a whole number >= 1"):
        gb.run("planar10", reps=0)
    # A pickle is refused, not silently defaulted, when it is damaged or mixes two arms' parts.
    state = json.loads(b._b.state())
    baxter = gb.GoalBabbler("baxter")
    for key, value, message in [
        ("seed", -5, "not a pickled GoalBabbler"),
        ("config", 42, "not a pickled GoalBabbler"),
        ("config", json.loads(baxter._b.state())["config"], "does not belong to its config"),
    ]:
        damaged = dict(state, **{key: value})
        with pytest.raises(gb.InputError, match=message):
            gb._native.Babbler.restore(json.dumps(damaged))
    # The babbler is as it was.
    assert b.samples == 100


def test_fk_of_a_posture_too_large_to_compute_is_an_error_not_nan():
    with pytest.raises(gb.InputError, match=r"row 0: the posture gives no finite position .*1e308"):
        gb.fk("planar10", np.full(10, 1e308))


def test_the_readme_s_planar_example_prints_what_the_readme_says():
    import re
    import subprocess
    import sys
    from pathlib import Path

    repo = Path(__file__).resolve().parents[2]
    shown = re.search(r"It prints `([^`]+)`", (repo / "README.md").read_text()).group(1)
    out = subprocess.run(
        [sys.executable, str(repo / "python" / "examples" / "planar.py")], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip().splitlines()[-1] == shown, (out, shown)
