"""Sweeps: goalbabble.score rates a config as `goalbabble tune` does, and goalbabble.sweep's Optuna
objective runs one study from several processes on shared storage (optuna from PyPI, installed
by tools/test; this test fails, never skips, without it)."""

import statistics
import subprocess
import sys
import threading
import _thread
from pathlib import Path

import optuna
import pytest

import goalbabble as gb
from goalbabble.sweep import held_out, objective

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "optuna_sweep.py"
SHORT = {"schedule.epochs": 5}


def test_a_score_is_the_runs_final_validation_rmse_and_its_robust_figure():
    one = gb.score("planar10", seeds=[1], robust="mean", overrides=SHORT)
    run = gb.run("planar10", seed=1, overrides=SHORT)
    assert one["rmse_mm"] == [pytest.approx(run["summary"]["validation"]["rmse_m"] * 1000, rel=1e-12)]
    two = gb.score("planar10", seeds=[1, 2], overrides=SHORT)
    a, b = two["rmse_mm"]
    assert a == one["rmse_mm"][0] and b != a
    assert two["value_mm"] == pytest.approx(statistics.mean([a, b]) + statistics.stdev([a, b]), rel=1e-12)
    assert gb.score("planar10", seeds=[1, 2], robust="worst", overrides=SHORT)["value_mm"] == max(a, b)
    # The same seeds give the same figures.
    assert gb.score("planar10", seeds=[1, 2], overrides=SHORT) == two


def test_bad_scores_and_spaces_are_refused_with_what_was_expected():
    with pytest.raises(gb.InputError, match='robust should be "mean".*but is "median"'):
        gb.score("planar10", seeds=[1], robust="median", overrides=SHORT)
    with pytest.raises(gb.InputError, match="at least one seed"):
        gb.score("planar10", seeds=[], overrides=SHORT)
    with pytest.raises(gb.InputError, match="seeds should be a sequence"):
        gb.score("planar10", seeds="12", overrides=SHORT)
    with pytest.raises(gb.InputError, match="each seed should be a whole number"):
        gb.score("planar10", seeds=[1.5], overrides=SHORT)
    with pytest.raises(gb.ConfigError, match="llm.nonsense"):
        gb.score("planar10", seeds=[1], overrides={**SHORT, "llm.nonsense": 1})
    for space, what in [
        ({}, "should map config fields"),
        ({"llm.eta": (1.5, 0.2)}, "finite bounds lo < hi"),
        ({"llm.eta": (0.2, float("inf"))}, "finite bounds lo < hi"),
        ({"llm.eta": (0.0, 1.0, "log")}, "lo should be > 0"),
        ({"llm.eta": (0.2, 1.5, "linear")}, r"\(lo, hi\) or \(lo, hi, 'log'\)"),
    ]:
        with pytest.raises(gb.InputError, match=what):
            objective(space, "planar10")


def test_an_objective_suggests_every_field_and_keeps_each_seeds_figure():
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=3))
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    space = {"llm.eta": (0.2, 1.5), "llm.radius": (0.05, 0.3, "log"), "replay.passes": (1, 4)}
    study.optimize(objective(space, "planar10", overrides=SHORT, seeds=[1, 2]), n_trials=3)
    for t in study.trials:
        assert set(t.params) == set(space) and isinstance(t.params["replay.passes"], int)
        fields = {**SHORT, **t.params}
        assert t.value == gb.score("planar10", seeds=[1, 2], overrides=fields)["value_mm"]
        assert len(t.user_attrs["rmse_mm"]) == 2 and t.user_attrs["seeds"] == [1, 2]
    r = held_out(study.best_params, "planar10", overrides=SHORT, seeds=[7])
    assert r["best"]["seeds"] == [7] and r["start"]["value_mm"] > 0


def test_two_processes_share_one_study_on_sqlite(tmp_path):
    url = f"sqlite:///{tmp_path / 'sweep.db'}"
    args = [sys.executable, str(EXAMPLE), "--storage", url, "--trials", "3", "--epochs", "5"]
    procs = [subprocess.Popen(args, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    for p in procs:
        out, err = p.communicate(timeout=600)
        assert p.returncode == 0, err
        assert "3 trials done" in out
    study = optuna.load_study(study_name="planar10-llm", storage=url)
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(done) == 6
    assert len({t.user_attrs["pid"] for t in done}) == 2
    for t in done:
        rmse = t.user_attrs["rmse_mm"]
        assert t.value == pytest.approx(statistics.mean(rmse) + statistics.stdev(rmse), rel=1e-9)
    report = subprocess.run(args[:4] + ["--epochs", "5", "--report"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert report.returncode == 0, report.stderr
    assert "best of 6 trials" in report.stdout and "held out (seeds 101-103" in report.stdout


def test_ctrl_c_stops_a_score_within_a_moment():
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    with pytest.raises(KeyboardInterrupt, match="score stopped"):
        gb.score("planar10", seeds=[1, 2], overrides={"schedule.epochs": 1_000_000})
    timer.cancel()
