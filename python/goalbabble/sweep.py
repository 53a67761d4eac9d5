"""Sweeps of goalbabble's settings with Optuna, in one process or in many on shared storage.

:func:`objective` turns a search space over config fields into an Optuna objective: each trial
suggests values, :func:`goalbabble.score` runs the config with them on several seeds and returns
the robust figure (mm). Optuna picks the next values and keeps every trial in its storage; with a
storage that several processes open (SQLite on a local disk, a journal file or a database server
on a cluster) the processes share one study. :func:`held_out` runs the best point and the start
again on seeds the sweep never saw, so that the result reported is not the one tuned on.
``python/examples/optuna_sweep.py`` is a whole sweep; docs/python.md shows it under Slurm.

Optuna is not a dependency of goalbabble: this module never imports it, it only calls the trial's
``suggest_*`` and ``set_user_attr``.
"""

from __future__ import annotations

import os
import socket
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple, Union

from . import PathLike, score
from ._errors import InputError

__all__ = ["objective", "held_out", "Space"]

#: A search space: each config field (``"llm.eta"``) and its range, ``(lo, hi)`` or
#: ``(lo, hi, "log")``; whole-number bounds make a whole-number field (``"replay.passes": (1, 6)``).
Space = Mapping[str, Union[Tuple[float, float], Tuple[float, float, str]]]


def _ranges(space: Space) -> Dict[str, Tuple[Any, Any, bool]]:
    """The space checked: every range ``lo < hi``, finite, and at most a ``"log"`` mark."""
    if not isinstance(space, Mapping) or not space:
        raise InputError(f"space should map config fields to (lo, hi) ranges, but is {space!r}")
    checked = {}
    for key, r in space.items():
        if not isinstance(key, str) or not key:
            raise InputError(f"space: a field should be a config key such as 'llm.eta', but is {key!r}")
        if not isinstance(r, (tuple, list)) or len(r) not in (2, 3) or (len(r) == 3 and r[2] != "log"):
            raise InputError(f"space[{key!r}] should be (lo, hi) or (lo, hi, 'log'), but is {r!r}")
        lo, hi = r[0], r[1]
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (lo, hi))
        if not numbers or not (float("-inf") < lo < hi < float("inf")):
            raise InputError(f"space[{key!r}] should have finite bounds lo < hi, but is {r!r}")
        log = len(r) == 3
        if log and lo <= 0:
            raise InputError(f"space[{key!r}] is searched on a log scale, so lo should be > 0, but is {lo}")
        checked[key] = (lo, hi, log)
    return checked


def objective(
    space: Space,
    preset: Optional[str] = None,
    config: Optional[PathLike] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    *,
    seeds: Sequence[int] = (1, 2, 3),
    robust: str = "mean+std",
) -> Callable[[Any], float]:
    """An Optuna objective (``study.optimize(objective(...))``) over the config fields of
    ``space``: a trial suggests each field in its range, the config (``preset``, ``config``,
    ``overrides``, then the suggested values) is scored on ``seeds`` by ``robust``
    (:func:`goalbabble.score`) and the trial's value is that figure in mm. Each trial also keeps,
    as user attributes, every seed's RMSE (``rmse_mm``), the seeds, and the host and process that
    ran it. Keep ``seeds`` apart from those you report on (:func:`held_out`)."""
    ranges = _ranges(space)
    base = dict(overrides or {})
    seeds = list(seeds)

    def run_trial(trial: Any) -> float:
        values = {}
        for key, (lo, hi, log) in ranges.items():
            if isinstance(lo, int) and isinstance(hi, int):
                values[key] = trial.suggest_int(key, lo, hi, log=log)
            else:
                values[key] = trial.suggest_float(key, float(lo), float(hi), log=log)
        s = score(preset, config, {**base, **values}, seeds=seeds, robust=robust)
        trial.set_user_attr("rmse_mm", s["rmse_mm"])
        trial.set_user_attr("seeds", s["seeds"])
        trial.set_user_attr("host", socket.gethostname())
        trial.set_user_attr("pid", os.getpid())
        return s["value_mm"]

    return run_trial


def held_out(
    params: Mapping[str, Any],
    preset: Optional[str] = None,
    config: Optional[PathLike] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    *,
    seeds: Sequence[int] = (101, 102, 103),
    robust: str = "mean+std",
) -> Dict[str, Dict[str, Any]]:
    """The start (the config as it is) and ``params`` (say, ``study.best_params``) scored on
    ``seeds``, which should be seeds the sweep did not tune on: ``{"start": score, "best":
    score}``, each as :func:`goalbabble.score` returns it."""
    base = dict(overrides or {})
    return {
        "start": score(preset, config, base, seeds=seeds, robust=robust),
        "best": score(preset, config, {**base, **dict(params)}, seeds=seeds, robust=robust),
    }
