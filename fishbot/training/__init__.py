"""The training recipe the model zoo was made with, as a library (``fishbot-train`` is its CLI).

Every run is the stock ``lerobot-train`` (a subprocess, so each run is exactly the command a user can
type); this package plans them and makes the whole recipe resumable:

* :mod:`~fishbot.training.configuration`: :class:`TrainConfig`, the flags;
* :mod:`~fishbot.training.schedules`: the ``two_stage`` and ``joint`` schedules as runs, and one
  resumable run (:func:`train_run`);
* :mod:`~fishbot.training.dagger`: DAgger rounds (:func:`record_round`, :func:`aggregate`,
  :func:`pin_stats`, :func:`dagger`);
* :mod:`~fishbot.training.recipe`: :func:`plan` (checks everything, writes nothing) and :func:`train`.

Example::

    from fishbot.training import TrainConfig, train
    from fishbot.training.configuration import DatasetArgs, PolicyArgs

    cfg = TrainConfig(policy=PolicyArgs(type="cmvae"), dataset=DatasetArgs(root="outputs/datasets/x"))
    checkpoint = train(cfg, extra=["--policy.device=cpu"])
"""

from fishbot.training.checkpoints import resolve_checkpoint
from fishbot.training.configuration import TrainConfig
from fishbot.training.dagger import aggregate, dagger, pin_stats, record_round
from fishbot.training.recipe import TrainPlan, plan, run, train
from fishbot.training.schedules import Stage, dataset_args, finished, is_staged, split_passthrough, train_run

__all__ = [
    "Stage",
    "TrainConfig",
    "TrainPlan",
    "aggregate",
    "dagger",
    "dataset_args",
    "finished",
    "is_staged",
    "pin_stats",
    "plan",
    "record_round",
    "resolve_checkpoint",
    "run",
    "split_passthrough",
    "train",
    "train_run",
]
