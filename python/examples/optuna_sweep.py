"""A sweep of goalbabble's LLM rate and width with Optuna, shared by every process that opens the
same storage: run it once, or start it in several shells, on several machines or as a Slurm array
(docs/python.md) and each process adds its trials to the one study.

    pip install goalbabble optuna
    python optuna_sweep.py --storage sqlite:///sweep.db --trials 20
    python optuna_sweep.py --storage sqlite:///sweep.db --report      # the best point, held out

``--storage`` is any Optuna storage URL (SQLite for processes on one machine; PostgreSQL or MySQL
for many) or a path ending in ``.log``: a journal file, which processes on a shared file system
(NFS) can append to safely where SQLite cannot. The sweep tunes on seeds 1–3 and reports on 101–103.
"""

import argparse
import time

import optuna

from goalbabble.sweep import held_out, objective

SPACE = {"llm.eta": (0.2, 1.5), "llm.radius": (0.05, 0.3, "log")}


def storage(url: str):
    """An Optuna storage: a journal file for a path ending in .log, else a database URL."""
    if url.endswith(".log"):
        journal = optuna.storages.journal
        backend = getattr(journal, "JournalFileBackend", None) or journal.JournalFileStorage
        return optuna.storages.JournalStorage(backend(url))
    # Processes that start together (a Slurm array) race to create the database's tables: the
    # losers try again once the winner has made them. Several processes writing one SQLite file
    # wait for each other instead of failing.
    connect = {"connect_args": {"timeout": 60}} if url.startswith("sqlite") else {}
    for attempt in range(5):
        try:
            return optuna.storages.RDBStorage(url, engine_kwargs=connect)
        except Exception:  # the table race surfaces as the database driver's own IntegrityError
            if attempt == 4:
                raise
            time.sleep(1.0 + attempt)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--storage", required=True, help="an Optuna storage URL, or a journal file NAME.log")
    p.add_argument("--study", default="planar10-llm", help="the study's name (shared by the processes)")
    p.add_argument("--preset", default="planar10")
    p.add_argument("--trials", type=int, default=10, help="trials this process runs")
    p.add_argument("--epochs", type=int, default=None, help="schedule.epochs of every run (default: the preset's)")
    p.add_argument("--report", action="store_true", help="score the best point and the start on held-out seeds")
    a = p.parse_args()

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    overrides = {} if a.epochs is None else {"schedule.epochs": a.epochs}
    study = optuna.create_study(
        study_name=a.study,
        storage=storage(a.storage),
        load_if_exists=True,
        direction="minimize",
        # Seeded per process would repeat the same points in every process: leave it unseeded.
        sampler=optuna.samplers.TPESampler(n_startup_trials=5),
    )
    if a.report:
        r = held_out(study.best_params, a.preset, overrides=overrides, seeds=(101, 102, 103))
        print(f"best of {len(study.trials)} trials: {study.best_params}, {study.best_value:.2f} mm on the tuning seeds")
        print(f"held out (seeds 101-103, {r['best']['robust']}): start {r['start']['value_mm']:.2f} mm, best {r['best']['value_mm']:.2f} mm")
        return
    study.optimize(objective(SPACE, a.preset, overrides=overrides, seeds=(1, 2, 3)), n_trials=a.trials)
    print(f"{a.trials} trials done; the study has {len(study.trials)}, best {study.best_value:.2f} mm: {study.best_params}")


if __name__ == "__main__":
    main()
