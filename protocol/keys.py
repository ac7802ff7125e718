"""Key expressions, all under selfnav/<run>/, and the one table of who publishes and who subscribes to each."""

from __future__ import annotations

import re

_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


def _check(part: str, what: str) -> str:
    if not _NAME.match(part):
        raise ValueError(f"{what} {part!r}: use letters, digits, '_', '-' and '.' only")
    return part


def traj(run: str, actor: str) -> str:
    return f"selfnav/{_check(run, 'run')}/traj/{_check(actor, 'actor id')}"


def walk(run: str, actor: str) -> str:
    return f"selfnav/{_check(run, 'run')}/walk/{_check(actor, 'actor id')}"


def weights(run: str, model: str) -> str:
    return f"selfnav/{_check(run, 'run')}/weights/{_check(model, 'model')}"


def control(run: str) -> str:
    return f"selfnav/{_check(run, 'run')}/control"


def stats(run: str, role: str, ident: str) -> str:
    return f"selfnav/{_check(run, 'run')}/stats/{_check(role, 'role')}/{_check(ident, 'id')}"


def alive(run: str, role: str, ident: str) -> str:
    return f"selfnav/{_check(run, 'run')}/alive/{_check(role, 'role')}/{_check(ident, 'id')}"


def all_of(run: str, kind: str) -> str:
    """The wildcard over one kind of key: traj, walk, weights, stats or alive."""
    return f"selfnav/{_check(run, 'run')}/{kind}/**"


# The whole wiring, read top to bottom: key, message type, publisher, subscribers.
WIRING = (
    ("selfnav/<run>/walk/<actor>", "walk", "actor (stage rnet)", "learner"),
    ("selfnav/<run>/traj/<actor>", "traj", "actor (stages explore, navigate)", "learner, recorder"),
    ("selfnav/<run>/weights/<model>", "weights", "learner", "actors, recorder"),
    ("selfnav/<run>/control", "control", "learner", "actors"),
    ("selfnav/<run>/stats/<role>/<id>", "stats", "actors, learner", "learner, dashboard"),
    ("selfnav/<run>/alive/<role>/<id>", "liveliness token", "every process", "learner, launcher"),
)
