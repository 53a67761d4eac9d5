"""goalbabble: a robot arm learns its own inverse kinematics online by goal babbling.

The learning core is Rust (the same ``GoalBabbler`` the ``goalbabble`` command runs); this package
drives it from Python. Build a :class:`GoalBabbler` from a preset, a TOML config or overrides, let it
propose joint commands and tell it where the hand went (:meth:`GoalBabbler.step` with any callable
``q -> x``), then ask it for postures (:meth:`GoalBabbler.inverse`). :func:`run` and :func:`table1`
run whole experiments on the built-in simulated bodies; :func:`score` rates a config over seeds, the
figure a sweep minimises (:mod:`goalbabble.sweep` for Optuna). Reference: docs/python.md.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _native
from ._errors import ConfigError, Error, FileError, InputError, RobotError

__all__ = [
    "GoalBabbler",
    "Model",
    "load",
    "run",
    "score",
    "table1",
    "fk",
    "init_config",
    "presets",
    "preset_toml",
    "Error",
    "ConfigError",
    "InputError",
    "FileError",
    "RobotError",
]

__version__ = "0.3.0"

PathLike = Union[str, "os.PathLike[str]"]


def _toml_value(key: str, value: Any) -> str:
    """A Python value as a TOML literal for ``--set key=value``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(key, v) for v in value) + "]"
    raise ConfigError(f"{key}: a config value should be a bool, number, string or list, but is {type(value).__name__}")


def _flatten(prefix: str, values: Mapping[str, Any], out: List[str]) -> None:
    for k, v in values.items():
        if not isinstance(k, str):
            raise ConfigError(f"config keys should be strings, but {k!r} is {type(k).__name__}")
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            _flatten(key + ".", v, out)
        else:
            out.append(f"{key}={_toml_value(key, v)}")


def _overrides(overrides: Optional[Mapping[str, Any]], kwargs: Mapping[str, Any]) -> List[str]:
    """``{"llm.eta": 0.5}``, ``{"llm": {"eta": 0.5}}`` and ``llm__eta=0.5`` as ``--set`` strings."""
    out: List[str] = []
    if overrides is not None:
        if not isinstance(overrides, Mapping):
            raise ConfigError(f"overrides should be a dict of config fields, but is {type(overrides).__name__}")
        _flatten("", overrides, out)
    _flatten("", {k.replace("__", "."): v for k, v in kwargs.items()}, out)
    return out


def _path(p: Optional[PathLike]) -> Optional[str]:
    return None if p is None else os.fspath(p)


def _floats(x: Any, what: str, ndim: Sequence[int]) -> np.ndarray:
    """``x`` as a C-contiguous float64 array of one of the dimensions ``ndim``."""
    try:
        a = np.asarray(x)
    except Exception as e:  # a ragged list, an object numpy cannot take
        raise InputError(f"{what} should be an array of numbers, but numpy cannot read it: {e}") from None
    if a.dtype.kind not in "if":
        raise InputError(
            f"{what} should hold real numbers (float64), but its dtype is {a.dtype}"
            + (" (flags or bytes, such as an image, are not positions or postures)" if a.dtype.kind in "bu" else "")
        )
    if a.ndim not in ndim:
        shapes = " or ".join(f"{d}-D" for d in ndim)
        raise InputError(f"{what} should be {shapes}, but has shape {a.shape}")
    return np.ascontiguousarray(a, dtype=np.float64)


def _count(v: Any, what: str, least: int = 0) -> int:
    """``v`` as a whole number >= ``least``: an ``int`` (or numpy integer), never a float, a bool or
    a string."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
        raise InputError(f"{what} should be a whole number >= {least}, but is {v!r}")
    if v < least:
        raise InputError(f"{what} should be a whole number >= {least}, but is {v}")
    return int(v)


def _finite(a: np.ndarray, what: str) -> np.ndarray:
    bad = ~np.isfinite(a)
    if bad.any():
        i = tuple(int(v) for v in np.argwhere(bad)[0])
        raise InputError(f"{what} should be finite, but holds {a[i]} at index {i if len(i) > 1 else i[0]}")
    return a


class Model:
    """A saved ``model.json`` read back: the learned inverse estimate (the sample memory's when the
    model has one, else the LLM's), without the babbler that learned it."""

    def __init__(self, native: Any) -> None:
        self._m = native

    @property
    def n(self) -> int:
        """Task dimensions (the size of a target)."""
        return self._m.n

    @property
    def m(self) -> int:
        """Joints (the size of a posture)."""
        return self._m.m

    @property
    def joints(self) -> list:
        """The learned arm's joint names (the columns ``goalbabble reach`` prints)."""
        return self._m.joints

    def inverse(self, x: Any) -> np.ndarray:
        """The posture for target ``x`` (shape ``(n,)``), or one row per target of an ``(N, n)``
        array, clipped to the learned arm's joint limits, as ``goalbabble reach`` prints them. A
        target farther than twice the prototype radius from every position the model learned
        gets a ``RuntimeWarning``: its posture is an extrapolation. Raises :class:`FileError`
        when the arm's body (its URDF) cannot be found from the model's folder."""
        q = _inverse(self._m, x, self.n)
        a = np.asarray(x, dtype=float).reshape(-1, self.n)
        far = self._m.outside(a)
        if far:
            row, d = far[0]
            warnings.warn(
                f"{len(far)} of {len(a)} targets are outside the region the model learned (row {row}: "
                f"{d:.3g} m from every learned position); their postures are extrapolations",
                RuntimeWarning,
                stacklevel=2,
            )
        return q

    def to_json(self) -> str:
        """The file's text, as ``goalbabble`` writes it."""
        return self._m.json()


def _inverse(native: Any, x: Any, n: int) -> np.ndarray:
    a = _finite(_floats(x, "x", (1, 2)), "x")
    if a.shape[-1] != n:
        raise InputError(f"x should have {n} values per target, but has {a.shape[-1]}")
    if a.ndim == 1:
        return native.inverse(a[None, :])[0]
    return native.inverse(a)


def load(path: PathLike) -> Model:
    """Reads a ``model.json`` written by ``goalbabble run`` or :meth:`GoalBabbler.save`."""
    p = os.fspath(path)
    try:
        with open(p, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise FileError(f"cannot read {p}: {e.strerror or e}") from None
    return Model(_native.Model.parse(text, p))


def _restore(state: str) -> "GoalBabbler":
    b = GoalBabbler.__new__(GoalBabbler)
    b._b = _native.Babbler.restore(state)
    return b


class GoalBabbler:
    """The goal-babbling learner of a config (docs/design.md §1): it proposes joint commands and
    learns from where the hand went.

    Build it from a preset name (``"planar10"``, ``"baxter"``, … see :func:`presets`), a
    TOML config file, and overrides of any config field as a dict (``{"llm.eta": 0.5}`` or nested
    ``{"llm": {"eta": 0.5}}``) or keywords with ``__`` for the dot (``schedule__epochs=10``); the
    same fields and checks as ``goalbabble run`` (a bad value raises :class:`ConfigError` with the
    CLI's message). ``seed`` defaults to the config's, ``repetition`` to 0 (the CLI's first run).

    The loop: ``q = gb.next_command()``, execute ``q``, ``gb.observe(x)`` with the observed hand
    position (or ``gb.refused()`` / ``gb.failed()``); :meth:`step` does both with a callable
    ``robot(q) -> x``. Every 100 (``schedule.samples_per_epoch``) samples an epoch ends (replay,
    phases). Nothing that raises changes what was learned.
    """

    def __init__(
        self,
        preset: Optional[str] = None,
        config: Optional[PathLike] = None,
        overrides: Optional[Mapping[str, Any]] = None,
        *,
        seed: Optional[int] = None,
        repetition: int = 0,
        **fields: Any,
    ) -> None:
        seed = None if seed is None else _count(seed, "seed")
        self._b = _native.Babbler(preset, _path(config), _overrides(overrides, fields), seed, _count(repetition, "repetition"))

    @classmethod
    def from_arrays(
        cls,
        limits: Any,
        home: Any,
        goals: Any,
        *,
        seed: int = 1,
        size: Optional[float] = None,
        samples_per_epoch: Optional[int] = None,
    ) -> "GoalBabbler":
        """A babbler without a config, as the Rust ``GoalBabbler::builder`` builds one: ``limits``
        the joint limits (``(lo, hi)``, each ``m`` values), ``home`` the home posture and the hand
        position observed there (``(q_home, x_home)``), ``goals`` the positions to babble towards
        (``k × n``). ``size`` (m) chooses goalbabble's recommended parameters for an arm of that
        size (``None``: the paper's); ``samples_per_epoch`` defaults to 100. It learns, answers
        :meth:`inverse` and pickles like any babbler; what needs a config (:meth:`targets`,
        :meth:`evaluate`, :meth:`save`, :attr:`config`) raises :class:`InputError`."""
        lo, hi = (_finite(_floats(v, f"limits[{i}]", (1,)), f"limits[{i}]") for i, v in enumerate(limits))
        q_home, x_home = (_finite(_floats(v, w, (1,)), w) for v, w in zip(home, ("home[0] (q_home)", "home[1] (x_home)")))
        g = _finite(_floats(goals, "goals", (1, 2)), "goals")
        if g.ndim == 1:
            g = g.reshape(1, -1)
        b = cls.__new__(cls)
        b._b = _native.Babbler.from_arrays(
            lo.tolist(), hi.tolist(), q_home.tolist(), x_home.tolist(), g, _count(seed, "seed"),
            None if size is None else float(size),
            None if samples_per_epoch is None else _count(samples_per_epoch, "samples_per_epoch", 1),
        )
        return b

    # The loop.
    def next_command(self) -> np.ndarray:
        """The joint command to execute next (a fresh array of ``m`` values, within the joint
        limits); asking again before :meth:`observe` gives the same command."""
        return self._b.next_command()

    def observe(self, x: Any) -> Dict[str, Any]:
        """Learns where the hand went after the last command: ``x`` of ``n`` finite values (m).
        Returns what the sample did: ``step`` ("goal" or "home"), ``goal``, ``learned``,
        ``weight``, ``grew``, ``trial_goal`` / ``trial_error`` (when a goal trial ended) and
        ``epoch_ended``. A position of the wrong size or with NaN raises :class:`InputError` and
        leaves the command pending."""
        return self._b.observe(_floats(x, "x", (1,)))

    def refused(self, reason: str = "refused") -> Dict[str, Any]:
        """The robot declined the last command (not learned; the movement goes on). Too many in a
        row raise :class:`RobotError`."""
        return self._b.skip(False, str(reason))

    def failed(self, reason: str = "failed") -> Dict[str, Any]:
        """The last command failed (an error reply, a timeout); treated like a refusal."""
        return self._b.skip(True, str(reason))

    def step(self, robot: Callable[[np.ndarray], Any]) -> Dict[str, Any]:
        """One sample on ``robot``, any callable ``q -> x`` (a simulator, a lab's client):
        :meth:`next_command`, ``robot(q)``, :meth:`observe`. An exception from ``robot`` propagates
        and nothing is learned (the command stays pending)."""
        q = self._b.next_command()
        return self.observe(robot(q))

    def babble(self, robot: Callable[[np.ndarray], Any], samples: int) -> int:
        """``samples`` learned samples on ``robot`` (refusals are not counted); returns the
        samples learned so far in all."""
        target = self.samples + _count(samples, "samples")
        while self.samples < target:
            self.step(robot)
        return self.samples

    def evaluate(self, robot: Callable[[np.ndarray], Any], which: str = "test") -> Dict[str, Any]:
        """The learned inverse executed on ``robot`` (``q -> x``, or ``None`` to refuse) for the
        ``"train"``, ``"test"`` or ``"goals"`` targets, as ``goalbabble run`` evaluates on a robot
        (docs/robot.md): the home observed 10 times, then each target's posture 3 times, an outlier
        rejected. Returns ``rmse_m`` (the observation noise removed in quadrature, the figure to
        read as the robot's accuracy), ``observed_rmse_m``, ``max_observed_m``, ``noise_sigma_m``
        (estimated from the repeats), ``home_offset_m`` (the robot's hand at home from the model's),
        ``targets`` (scored), ``lost``, ``movements``, ``observations`` and ``outliers``. Nothing is
        learned. An exception from ``robot`` propagates."""
        return self._b.evaluate(robot, which)

    def end_epoch(self) -> None:
        """Ends the epoch in progress now (replay, the guard's check); epochs end by themselves."""
        self._b.end_epoch()

    # Queries.
    def inverse(self, x: Any) -> np.ndarray:
        """``clip(g(x))``: the learned posture for target ``x`` (shape ``(n,)`` → ``(m,)``), or one
        row per target of an ``(N, n)`` array (→ ``(N, m)``)."""
        return _inverse(self._b, x, self.n)

    def inverse_from(self, x: Any, q0: Any) -> Dict[str, Any]:
        """The OARBF's solution for target ``x`` by output feedback from posture ``q0`` (associative
        goal babbling; which solution depends on the start): ``{"q", "converged", "iterations",
        "residual"}``, ``residual`` the network's own check of the answer (normalised units; large
        where it has not learned the target, see docs/design.md §14).
        Raises :class:`InputError` without an OARBF (an ``[oarbf]`` table)."""
        a = _finite(_floats(x, "x", (1,)), "x")
        b = _finite(_floats(q0, "q0", (1,)), "q0")
        q, converged, iterations, residual = self._b.inverse_from(a, b)
        return {"q": q, "converged": converged, "iterations": iterations, "residual": residual}

    # Files.
    def save(self, path: PathLike) -> None:
        """Writes ``model.json``, the same file ``goalbabble run`` writes (``goalbabble reach`` and
        :func:`load` read it)."""
        p = os.fspath(path)
        text = self._b.model_json()
        try:
            # goalbabble's temporary name (never a user's file), renamed over the target.
            head, tail = os.path.split(p)
            tmp = os.path.join(head, f".goalbabble-tmp{os.getpid()}.{tail}")
            try:
                with open(tmp, "w", encoding="utf-8") as f:
                    f.write(text)
                os.replace(tmp, p)
            finally:
                if os.path.exists(tmp):
                    os.remove(tmp)
        except OSError as e:
            raise FileError(f"cannot write {p}: {e.strerror or e}") from None

    load = staticmethod(load)

    def __reduce__(self) -> Any:
        # The whole state (config, seed, every learner, random streams): a copy continues exactly.
        return (_restore, (self._b.state(),))

    # What it is.
    @property
    def n(self) -> int:
        """Task dimensions (the size of a position)."""
        return self._b.n

    @property
    def m(self) -> int:
        """Joints (the size of a command)."""
        return self._b.m

    @property
    def samples(self) -> int:
        """Samples learned so far."""
        return self._b.samples

    @property
    def refusals(self) -> int:
        """Commands refused or failed so far."""
        return self._b.refusals

    @property
    def trials(self) -> int:
        """Goal trials ended so far."""
        return self._b.trials

    @property
    def epochs(self) -> int:
        """Epochs ended so far."""
        return self._b.epochs

    @property
    def phase(self) -> int:
        """The phase in progress (associative goal babbling; 0 otherwise)."""
        return self._b.phase

    @property
    def prototypes(self) -> int:
        """The LLM's prototypes."""
        return self._b.prototypes

    @property
    def name(self) -> str:
        """The config's name."""
        return self._b.name

    @property
    def config(self) -> Dict[str, Any]:
        """The whole merged config, as ``goalbabble config`` prints it (a dict)."""
        return json.loads(self._b.config_json())

    def targets(self, which: str = "train") -> np.ndarray:
        """The config's ``"train"`` (validation), ``"test"`` or ``"goals"`` targets, ``(N, n)``."""
        return self._b.targets(which)

    def __repr__(self) -> str:
        return f"GoalBabbler({self.name!r}, n={self.n}, m={self.m}, samples={self.samples}, epochs={self.epochs})"


def run(
    preset: Optional[str] = None,
    config: Optional[PathLike] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    *,
    reps: int = 1,
    seed: Optional[int] = None,
    out: Optional[PathLike] = None,
    force: bool = False,
    **fields: Any,
) -> Union[Dict[str, Any], List[Dict[str, Any]]]:
    """Runs a config on its simulated body, as ``goalbabble run`` does (the GIL released): one
    repetition gives ``{"summary": dict, "epochs": list of dicts}`` (``summary.json`` and
    ``epochs.csv`` as Python objects; ``pandas.DataFrame(result["epochs"])`` takes them as they
    are), ``reps > 1`` a list of those. With ``out`` every result file is written there, as the
    CLI writes them (repetitions in ``rep-NNN`` folders, their means beside); a folder that holds
    another run raises :class:`FileError` unless ``force``. Ctrl-C raises ``KeyboardInterrupt``
    within a moment, after writing what was learned."""
    reps = _count(reps, "reps", 1)
    seed = None if seed is None else _count(seed, "seed")
    outcomes = _native.run(preset, _path(config), _overrides(overrides, fields), reps, seed, _path(out), bool(force))
    results = [{"summary": json.loads(s), "epochs": json.loads(e)} for s, e in outcomes]
    return results[0] if reps == 1 else results


def score(
    preset: Optional[str] = None,
    config: Optional[PathLike] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    *,
    seeds: Sequence[int] = (1, 2, 3),
    robust: str = "mean+std",
    **fields: Any,
) -> Dict[str, Any]:
    """How well a config learns, as ``goalbabble tune`` rates each point: one run per seed on its
    simulated body (in parallel, the GIL released) and the robust figure of their final validation
    RMSEs (the OARBF's feedback queries when one learns, else the LLM's). ``robust`` is ``"mean"``,
    ``"mean+std"`` (the default: a config that works on most seeds and collapses on one does not
    win), ``"mean+Kstd"`` (e.g. ``"mean+2std"``) or ``"worst"``. Returns ``{"value_mm": float,
    "rmse_mm": [one per seed], "seeds": [...], "robust": str}``; a run that ended in NaN counts as
    ``1.8e308`` mm, the worst possible. The same seeds give the same figures. Ctrl-C raises
    ``KeyboardInterrupt`` within a moment."""
    if isinstance(seeds, (str, bytes)) or not isinstance(seeds, Sequence):
        raise InputError(f"seeds should be a sequence of whole numbers >= 0, but is {seeds!r}")
    chosen = [_count(s, "each seed") for s in seeds]
    value, finals = _native.score(preset, _path(config), _overrides(overrides, fields), chosen, str(robust))
    mm = lambda v: v * 1000.0 if v < 1e300 else v  # noqa: E731 (the worst possible stays finite)
    return {"value_mm": mm(value), "rmse_mm": [mm(v) for v in finals], "seeds": chosen, "robust": str(robust)}


def table1(
    methods: Optional[Sequence[str]] = None,
    *,
    reps: int = 20,
    seed: int = 1,
    learner: str = "paper",
    overrides: Optional[Mapping[str, Any]] = None,
    **fields: Any,
) -> List[Dict[str, Any]]:
    """The paper's Table I (``goalbabble table1``): one dict per row (``table1.csv``'s columns),
    ``reps`` repetitions of ``seed`` each; ``methods`` picks rows (``"random"``,
    ``"interest"``, …, default all), ``learner="goalbabble"`` gives every row goalbabble's
    learner. Repetitions run one after the other here (the CLI runs them in parallel)."""
    reps = _count(reps, "reps", 1)
    keys = None if methods is None else [str(m) for m in methods]
    return json.loads(_native.table1(keys, reps, _count(seed, "seed"), str(learner), _overrides(overrides, fields)))


def fk(robot: str, q: Any) -> np.ndarray:
    """Hand positions of a robot (a preset's name, ``"baxter-left"``, ``"urdf:PATH#END_LINK"``)
    at posture ``q`` (``(m,)`` → ``(n,)``) or at every row of an ``(N, m)`` array (→ ``(N, n)``)."""
    a = _finite(_floats(q, "q", (1, 2)), "q")
    if a.ndim == 1:
        return _native.fk(str(robot), a[None, :])[0]
    return _native.fk(str(robot), a)


def init_config(
    robot: str,
    *,
    home_q: Optional[Sequence[float]] = None,
    noise: Optional[float] = None,
    name: Optional[str] = None,
    directory: PathLike = ".",
    agb: bool = False,
    second_home: Optional[Sequence[float]] = None,
) -> str:
    """``goalbabble init``: the text of a commented config for ``robot`` (``"urdf:ARM.urdf#LINK"``,
    ``"baxter-left"``, a preset's name) that runs as it is — its workspace, goals, test targets and
    goalbabble's defaults scaled to the arm. ``directory`` is where the file will be written
    (relative URDF paths are resolved from there). Write it to a file and pass it as ``config``.
    ``agb=True`` (or a ``second_home`` posture) makes it associative goal babbling from two homes,
    the second on another solution branch (``goalbabble init --agb``, docs/config.md)."""
    q = None if home_q is None else [float(v) for v in home_q]
    q2 = None if second_home is None else [float(v) for v in second_home]
    return _native.init_config(
        str(robot), q, None if noise is None else float(noise), name, os.fspath(directory), bool(agb), q2
    )


def presets() -> List[str]:
    """The names of the embedded presets."""
    return _native.preset_toml(None).split("\n")


def preset_toml(name: str) -> str:
    """A preset's whole TOML, with comments (``goalbabble config --preset NAME``)."""
    return _native.preset_toml(str(name))
