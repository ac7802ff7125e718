"""The launcher's actor supervision, with fake processes and a fake clock: restart budget and seeds by hand."""

import pytest

from selfnav.runtime.runs import ActorPool, RestartBudgetSpent, actor_seed


class FakeProc:
    def __init__(self, i, seed):
        self.i, self.seed, self.rc = i, seed, None

    def poll(self):
        return self.rc


class Clock:
    t = 0.0

    def __call__(self):
        return self.t


def _pool(max_restarts, seed=3, healthy_s=600.0):
    spawned, lines, clock = [], [], Clock()

    def spawn(i, s, live):
        spawned.append(FakeProc(i, s))
        return spawned[-1]

    return ActorPool(spawn, seed, max_restarts, lines.append, healthy_s=healthy_s, clock=clock), spawned, lines, clock


def test_actor_seeds_worked_by_hand():
    # 1000 + 17 i + 100003 seed + 10000019 restarts
    assert actor_seed(0, 0) == 1000 and actor_seed(0, 2) == 1034
    assert actor_seed(3, 1) == 301026 and actor_seed(3, 1, restarts=2) == 20301064
    assert actor_seed(0, 0, restarts=17) != actor_seed(0, 1)  # many restarts never take another actor's seed


def test_each_actor_has_its_own_budget_and_a_crash_past_it_stops_the_run():
    pool, spawned, lines, clock = _pool(max_restarts=2)
    pool.start(0)
    pool.start(1)
    assert [p.seed for p in spawned] == [301009, 301026]
    spawned[1].rc = -9
    pool.check()
    assert [p.seed for p in spawned] == [301009, 301026, 10301045]  # a1 again, with its first restart's seed
    assert pool.procs["a1"] is spawned[2] and lines == ["actor a1 exited with -9: restarting (1/2)"]
    spawned[2].rc = -9
    spawned[0].rc = 1
    pool.check()
    assert [(p.i, p.seed) for p in spawned[3:]] == [(0, 10301028), (1, 20301064)]  # a0's budget is its own
    spawned[4].rc = -9
    with pytest.raises(RestartBudgetSpent, match=r"actor a1 exited with -9: its restart budget is spent \(2 restarts"):
        pool.check()
    assert len(spawned) == 5


def test_an_actor_that_ran_healthy_gets_its_budget_back():
    pool, spawned, lines, clock = _pool(max_restarts=1, healthy_s=600.0)
    pool.start(0)
    for k in range(4):  # each crash comes 700 s after the start before it
        clock.t += 700
        spawned[-1].rc = -9
        pool.check()
    assert len(spawned) == 5 and lines[-1] == "actor a0 exited with -9: restarting (1/1)"
    spawned[-1].rc = -9  # a crash right after a restart
    with pytest.raises(RestartBudgetSpent):
        pool.check()


def test_an_actor_that_exits_cleanly_is_not_restarted():
    pool, spawned, lines, _ = _pool(max_restarts=5)
    pool.start(0)
    spawned[0].rc = 0
    pool.check()
    assert len(spawned) == 1 and lines == []
