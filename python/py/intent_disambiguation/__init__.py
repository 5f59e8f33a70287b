"""Information-theoretic intent disambiguation for assistive shared control.

The controller, the MICO arm's kinematics and both simulation studies of
the Rust reference implementation (``intent-core`` and ``host-sim``), from
Python. Nothing of the algorithm is written in Python: every call goes to
the Rust core, which gives the same bits as the firmware and the
``host-sim`` command line.

* :class:`Controller` and :class:`MicoController`: one ``tick(u_h, state)``
  per control period, returning a :class:`Tick` (the blended command, the
  mode, whether it changed, ``g*``, ``alpha`` and the goal distribution).
* :func:`mico_forward`, :func:`mico_jacobian`, :func:`mico_joint_rates`
  (damped-least-squares inverse kinematics) and :func:`mico_step`.
* :func:`run_study` and :func:`run_arm_study`: host-sim's studies, returning
  the rows of ``trials.csv`` (bit for bit those of ``host-sim study``) and
  ``summary.json``.
* :class:`SharedControlEnv` (``intent_disambiguation.env``): a Gymnasium
  environment over one study trial, and :class:`PaperUser`, the study's
  simulated user as a policy.

Poses are flat float arrays: R2 ``[x, y]``, R3 ``[x, y, z]``, SE(2)
``[x, y, heading]``, SE(3) ``[x, y, z]`` followed by the rotation matrix
row by row (12 numbers). Modes are lists of zero-based dimension indices.
A configuration is a dict with the keys of host-sim's TOML files
(``default_config_toml()`` prints them); keys it leaves out keep the
defaults. Every error of the core is raised as ``ValueError`` with the
core's message.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence

from ._core import (
    Controller,
    MicoController,
    Tick,
    PointTrial,
    arm_tasks,
    default_config_toml,
    mico_forward,
    mico_jacobian,
    mico_joint_rates,
    mico_step,
    point_step,
    _run_arm_study,
    _run_study,
)

__all__ = [
    "Controller",
    "MicoController",
    "Tick",
    "PointTrial",
    "StudyResult",
    "arm_tasks",
    "default_config_toml",
    "mico_forward",
    "mico_jacobian",
    "mico_joint_rates",
    "mico_step",
    "parse_trials_csv",
    "point_step",
    "run_arm_study",
    "run_study",
    "SharedControlEnv",
    "PaperUser",
]

# Column types of host-sim's trials.csv (both studies).
_INT_COLUMNS = {"trial", "n_goals", "intended_goal", "steps", "mode_switches"}
_BOOL_COLUMNS = {"reached"}
_FLOAT_COLUMNS = {
    "sparsity",
    "onset",
    "total_assistance",
    "accuracy",
    "onset_s",
    "time_to_goal_s",
}


def _typed(column: str, text: str) -> Any:
    if column in _INT_COLUMNS:
        return int(text)
    if column in _BOOL_COLUMNS:
        if text not in ("true", "false"):
            raise ValueError(f"column {column}: {text!r} is not true or false")
        return text == "true"
    if column in _FLOAT_COLUMNS:
        # An empty time to goal: the goal was not reached.
        return None if text == "" else float(text)
    return text


def parse_trials_csv(text: str) -> List[Dict[str, Any]]:
    """The rows of a host-sim ``trials.csv`` as dicts of typed values.

    Integers become ``int``, ``reached`` a ``bool``, metrics ``float``
    (host-sim writes each as the shortest text that reads back to the same
    bits, so ``float`` recovers the exact value), an empty ``time_to_goal_s``
    ``None``; names stay strings.
    """
    reader = csv.DictReader(io.StringIO(text))
    return [{k: _typed(k, v) for k, v in row.items()} for row in reader]


@dataclass
class StudyResult:
    """What a study run returns.

    ``records``: one dict per (trial, condition), the rows of host-sim's
    ``trials.csv`` in its order; ``frame``: the same as a
    ``pandas.DataFrame`` when pandas is installed (else ``None``);
    ``summary``: host-sim's ``summary.json`` (configuration, conditions and
    per-group statistics); ``csv``: the ``trials.csv`` text itself.
    """

    records: List[Dict[str, Any]]
    summary: Dict[str, Any]
    csv: str
    frame: Any = field(default=None, repr=False)


def _result(csv_text: str, summary_text: str) -> StudyResult:
    records = parse_trials_csv(csv_text)
    try:
        import pandas as pd  # noqa: PLC0415
    except ImportError:
        frame = None
    else:
        frame = pd.DataFrame.from_records(records)
    return StudyResult(
        records=records, summary=json.loads(summary_text), csv=csv_text, frame=frame
    )


def run_study(
    config: Optional[Dict[str, Any]] = None,
    trials: Optional[int] = None,
    seed: Optional[int] = None,
    spaces: Optional[Sequence[str]] = None,
    threads: Optional[int] = None,
) -> StudyResult:
    """Runs the point-robot study (paper preset, with ``config`` over it).

    ``trials``, ``seed`` and ``spaces`` (``"r2"``, ``"r3"``, ``"se2"``,
    ``"se3"``) replace the configuration's, as ``host-sim study``'s flags
    do; ``threads`` is the worker count (all cores when ``None``; results
    do not depend on it). The same arguments give rows bit-identical to
    ``host-sim study``'s ``trials.csv``.
    """
    csv_text, summary = _run_study(
        config,
        trials,
        seed,
        None if spaces is None else list(spaces),
        threads,
    )
    return _result(csv_text, summary)


def run_arm_study(
    config: Optional[Dict[str, Any]] = None,
    trials: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
) -> StudyResult:
    """Runs the MICO arm study (defaults, with ``config`` over them), as
    ``host-sim arm`` does; see :func:`run_study`."""
    csv_text, summary = _run_arm_study(config, trials, seed, threads)
    return _result(csv_text, summary)


def __getattr__(name: str) -> Any:
    # The environment needs gymnasium; import it only when asked for.
    if name in ("SharedControlEnv", "PaperUser"):
        from . import env  # noqa: PLC0415

        return getattr(env, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
