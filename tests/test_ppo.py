import math

import pytest
import torch

from selfnav.agent.config import preset
from selfnav.agent.nets import make_policy
from selfnav.learner.ppo import (RunningMoments, _explained_variance, distance_loss, distance_target, gae,
                                 hindsight_goals, hindsight_loss, make_optimizer, normalise_advantages, policy_forward,
                                 ppo_loss, ppo_update, reference_kl, scale_advantages)


def _slow_gae(r, v, d, last, gamma, lam):
    """A_t = sum_l (gamma lam)^l delta_{t+l}, the sum stopping at the end of the episode (paper-style reference)."""
    T = len(r)
    vals = list(v) + [last]
    delta = [r[t] + gamma * vals[t + 1] * (1 - d[t]) - vals[t] for t in range(T)]
    adv = []
    for t in range(T):
        a, w = 0.0, 1.0
        for u in range(t, T):
            a += w * delta[u]
            if d[u]:
                break
            w *= gamma * lam
        adv.append(a)
    return adv


def test_gae_hand_worked():
    # gamma = lam = 0.5, values 0: delta = r, A_2 = 4, A_1 = 2 + 0.25 * 4 = 3, A_0 = 1 + 0.25 * 3 = 1.75
    r = torch.tensor([[1.0, 2.0, 4.0]])
    adv, ret = gae(r, torch.zeros(1, 3), torch.zeros(1, 3, dtype=torch.bool), torch.zeros(1), 0.5, 0.5)
    assert adv.tolist() == [[1.75, 3.0, 4.0]]
    assert ret.tolist() == adv.tolist()
    # a done at t = 1 cuts the bootstrap: A_1 = 2, A_0 = 1 + 0.25 * 2 = 1.5
    d = torch.tensor([[False, True, False]])
    adv, _ = gae(r, torch.zeros(1, 3), d, torch.zeros(1), 0.5, 0.5)
    assert adv.tolist() == [[1.5, 2.0, 4.0]]


def test_gae_matches_slow_reference():
    g = torch.Generator().manual_seed(0)
    r, v = torch.randn(3, 17, generator=g), torch.randn(3, 17, generator=g)
    d = torch.rand(3, 17, generator=g) < 0.2
    last = torch.randn(3, generator=g)
    adv, _ = gae(r, v, d, last, 0.99, 0.95)
    for e in range(3):
        ref = _slow_gae(r[e].tolist(), v[e].tolist(), d[e].tolist(), float(last[e]), 0.99, 0.95)
        assert adv[e].tolist() == pytest.approx(ref, abs=1e-5)


def test_ppo_loss_hand_worked_and_mask():
    # ratio = e^{log 1.5} = 1.5 with A = 1 is clipped to 1.1; ratio 0.5 with A = -1 is clipped to 0.9 -> -0.9
    new = torch.log(torch.tensor([1.5, 0.5, 3.0]))
    old = torch.zeros(3)
    adv = torch.tensor([1.0, -1.0, 100.0])
    valid = torch.tensor([True, True, False])  # the third step is stale: it must count for nothing
    out = ppo_loss(new, old, adv, torch.tensor([1.0, 0.0, 9.0]), torch.tensor([0.0, 0.0, 0.0]),
                   torch.tensor([0.5, 0.5, 9.0]), valid, clip=0.1, value_coef=0.5, entropy_coef=0.01)
    assert out.policy.item() == pytest.approx(-(1.1 + -0.9) / 2)
    assert out.value.item() == pytest.approx(0.5 * (1.0 + 0.0) / 2)
    assert out.entropy.item() == pytest.approx(0.5)
    assert out.total.item() == pytest.approx(out.policy.item() + 0.5 * out.value.item() - 0.01 * 0.5)
    assert out.clipfrac.item() == pytest.approx(1.0)


def test_ppo_loss_gradcheck():
    torch.manual_seed(0)
    new = torch.randn(6, dtype=torch.double, requires_grad=True)
    val = torch.randn(6, dtype=torch.double, requires_grad=True)
    old, adv, ret = (torch.randn(6, dtype=torch.double) for _ in range(3))
    ent = torch.rand(6, dtype=torch.double)
    valid = torch.tensor([1, 1, 0, 1, 1, 0], dtype=torch.bool)
    f = lambda a, b: ppo_loss(a, old, adv, b, ret, ent, valid, 0.2, 0.5, 0.01).total  # noqa: E731
    assert torch.autograd.gradcheck(f, (new, val))


def _batch(cfg, E=2, T=10, J=4, D=8):
    g = torch.Generator().manual_seed(1)
    return {"obs": torch.randint(0, 255, (E, T, cfg.env.height, cfg.env.width, 3), dtype=torch.uint8, generator=g),
            "actions": torch.randint(0, 3, (E, T), generator=g), "logp": torch.full((E, T), -1.0986),
            "values": torch.zeros(E, T), "rewards": torch.rand(E, T, generator=g),
            "dones": torch.zeros(E, T, dtype=torch.bool), "valid": torch.ones(E, T, dtype=torch.bool),
            "t": torch.arange(T).repeat(E, 1), "last_value": torch.zeros(E), "mem": torch.randn(E, J, D, generator=g),
            "mem_step": torch.tensor([[0, 3, 5, -1]] * E)}


def test_ppo_update_runs_and_ignores_invalid_steps():
    cfg = preset("tiny")
    torch.manual_seed(0)
    pol = make_policy("explore", cfg, mem_dim=8)
    for m in pol.modules():
        if isinstance(m, torch.nn.Dropout):
            m.p = 0.0
    state = {k: v.clone() for k, v in pol.state_dict().items()}
    b = _batch(cfg)
    b["valid"][:, 6:] = False
    b["dones"][:, 5] = True  # the masked steps form their own episode, so no return flows from them
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    stats = ppo_update(pol, opt, sched, b, cfg.ppo, torch.Generator().manual_seed(0))
    assert {"losses/policy", "losses/value", "losses/entropy", "losses/approx_kl"} <= set(stats)
    after = {k: v.clone() for k, v in pol.state_dict().items()}
    # the same update with garbage in the masked steps gives the same weights
    pol.load_state_dict(state)
    b2 = {k: v.clone() for k, v in b.items()}
    b2["rewards"][:, 6:] = 1e6
    b2["actions"][:, 6:] = (b2["actions"][:, 6:] + 1) % 3
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    ppo_update(pol, opt, sched, b2, cfg.ppo, torch.Generator().manual_seed(0))
    for k, v in pol.state_dict().items():
        assert torch.allclose(v, after[k], atol=1e-6), k


def test_first_epoch_ratio_is_one_with_dropout():
    """Actors act with dropout off; the update must score the same actions the same way, so before any step the
    ratio is exactly 1 (no clipping, no KL) even with dropout > 0."""
    cfg = preset("tiny")
    cfg.policy.dropout = 0.3
    cfg.ppo.epochs, cfg.ppo.minibatches = 1, 1
    torch.manual_seed(0)
    pol = make_policy("explore", cfg, mem_dim=8)
    b = _batch(cfg)
    pol.eval()  # as the actors act
    with torch.no_grad():
        logits, values = policy_forward(pol, b)
        dist = torch.distributions.Categorical(logits=logits)
        b["logp"], b["values"] = dist.log_prob(b["actions"]), values
    pol.train()  # whatever mode the learner left it in
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    stats = ppo_update(pol, opt, sched, b, cfg.ppo, torch.Generator().manual_seed(0))
    assert stats["losses/clipfrac"] == 0.0
    assert abs(stats["losses/approx_kl"]) < 1e-7


def test_an_advantaged_action_becomes_more_likely():
    """One update on a batch where action 1 has a positive advantage everywhere (and the others negative) raises
    the log-probability of action 1 (with dropout on: the update scores as the actors act)."""
    cfg = preset("tiny")
    cfg.ppo.epochs, cfg.ppo.minibatches, cfg.ppo.lr, cfg.ppo.warmup_steps = 1, 1, 1e-3, 1
    torch.manual_seed(0)
    pol = make_policy("explore", cfg, mem_dim=8)
    b = _batch(cfg)
    b["actions"][:] = torch.tensor([1, 0, 2, 1, 1, 0, 2, 1, 1, 1])
    b["rewards"] = (b["actions"] == 1).float() * 2 - 1  # action 1 pays +1, the others -1
    b["dones"][:] = True  # one-step episodes: the advantage is the reward's sign
    pol.eval()
    with torch.no_grad():
        logits, values = policy_forward(pol, b)
        b["logp"] = torch.distributions.Categorical(logits=logits).log_prob(b["actions"])
        b["values"] = values
        before = torch.log_softmax(logits, -1)[..., 1].mean()
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    ppo_update(pol, opt, sched, b, cfg.ppo, torch.Generator().manual_seed(0))
    with torch.no_grad():
        after = torch.log_softmax(policy_forward(pol, b)[0], -1)[..., 1].mean()
    assert after > before + 1e-3


def test_ppo_policy_gradient_by_hand():
    """d L_policy / d logp for two valid steps (n = 2): inside the clip range -rho A / n = -1.05 * 2 / 2; a step
    clipped on the side of its advantage (rho 1.5 > 1.1, A > 0) has no gradient."""
    new = torch.log(torch.tensor([1.05, 1.5], dtype=torch.double)).requires_grad_()
    out = ppo_loss(new, torch.zeros(2, dtype=torch.double), torch.tensor([2.0, 1.0], dtype=torch.double),
                   torch.zeros(2, dtype=torch.double), torch.zeros(2, dtype=torch.double),
                   torch.zeros(2, dtype=torch.double), torch.ones(2, dtype=torch.bool), clip=0.1, value_coef=0.5,
                   entropy_coef=0.0)
    out.policy.backward()
    assert new.grad.tolist() == pytest.approx([-1.05, 0.0])


def test_value_target_is_the_return():
    """One-step episodes (every step done): the return is the reward, so before any step the value loss is
    0.5 mean((V - r)^2) over the batch (with the advantage as target it would be 0.5 mean((2V - r)^2))."""
    cfg = preset("tiny")
    cfg.ppo.epochs, cfg.ppo.minibatches, cfg.ppo.lr = 1, 1, 0.0
    torch.manual_seed(0)
    pol = make_policy("explore", cfg, mem_dim=8)
    b = _batch(cfg)
    b["dones"][:] = True
    pol.eval()
    with torch.no_grad():
        logits, values = policy_forward(pol, b)
        b["logp"] = torch.distributions.Categorical(logits=logits).log_prob(b["actions"])
        b["values"] = values
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    stats = ppo_update(pol, opt, sched, b, cfg.ppo, torch.Generator().manual_seed(0))
    assert stats["losses/value"] == pytest.approx(float(0.5 * ((values - b["rewards"]) ** 2).mean()), rel=1e-5)


def test_gae_keeps_the_dtype_and_bootstraps_from_last_value():
    r = torch.tensor([[1.0, 2.0]], dtype=torch.double)
    adv, ret = gae(r, torch.zeros(1, 2, dtype=torch.double), torch.zeros(1, 2, dtype=torch.bool),
                   torch.tensor([4.0]), 0.5, 1.0)
    # delta_1 = 2 + 0.5 * 4 = 4, delta_0 = 1; A_0 = 1 + 0.5 * 4 = 3
    assert adv.dtype == ret.dtype == torch.double and adv.tolist() == [[3.0, 4.0]]


def test_normalise_advantages_uses_the_valid_steps_only():
    adv = torch.tensor([1.0, 3.0, 100.0])
    valid = torch.tensor([True, True, False])
    # mean 2 and unbiased std sqrt(2) over the first two
    assert normalise_advantages(adv, valid).tolist() == pytest.approx([-1 / 2**0.5, 1 / 2**0.5, 98 / 2**0.5])
    assert normalise_advantages(adv, torch.tensor([False, True, False])).tolist() == pytest.approx([-2.0, 0.0, 97.0])
    assert normalise_advantages(torch.tensor([1.0, 3.0]), torch.zeros(2, dtype=torch.bool)).tolist() == \
        pytest.approx([-1.0, 1.0])  # no valid step: the mean of all, std 1


def test_explained_variance_hand_worked():
    y = torch.tensor([1.0, 3.0, 5.0, 9.0])
    p = torch.tensor([1.0, 3.0, 6.0, 0.0])
    valid = torch.tensor([True, True, True, False])
    # Var(y) = 4, Var(y - p) = Var([0, 0, -1]) = 1/3: 1 - 1/12
    assert _explained_variance(p, y, valid) == pytest.approx(11 / 12)
    assert math.isnan(_explained_variance(p, y, torch.tensor([True, False, False, False])))  # one step
    assert math.isnan(_explained_variance(p, torch.ones(4), valid))  # constant returns
    assert _explained_variance(y[:2], y[:2], torch.ones(2, dtype=torch.bool)) == 1.0  # two steps suffice
    small = torch.tensor([0.0, 0.5, 1.0])  # Var 0.25: a variance below 1 is still a variance
    assert _explained_variance(small, small, torch.ones(3, dtype=torch.bool)) == 1.0


def test_ppo_loss_kl_clipfrac_and_normaliser_hand_worked():
    new = torch.tensor([0.1, -0.2, 5.0])
    old = torch.zeros(3)
    z = torch.zeros(3)
    valid = torch.tensor([True, True, False])
    out = ppo_loss(new, old, z, z, z, z, valid, clip=0.15, value_coef=0.5, entropy_coef=0.0)
    want_kl = ((math.exp(0.1) - 1 - 0.1) + (math.exp(-0.2) - 1 + 0.2)) / 2
    assert out.approx_kl.item() == pytest.approx(want_kl, rel=1e-5)  # float32
    assert out.clipfrac.item() == pytest.approx(0.5)  # |e^-0.2 - 1| = 0.18 > 0.15; e^0.1 - 1 = 0.105 is not
    same = ppo_loss(z, z, z, z, z, z, valid, clip=0.0, value_coef=0.5, entropy_coef=0.0)
    assert same.clipfrac.item() == 0.0  # a ratio of exactly 1 is never clipped
    one = ppo_loss(z[:1], z[:1], z[:1], torch.tensor([2.0]), z[:1], z[:1], torch.tensor([True]), 0.1, 0.5, 0.0)
    assert one.value.item() == pytest.approx(0.5 * 4.0)  # normalised by one valid step


def test_optimizer_settings_and_warmup_by_hand():
    cfg = preset("tiny").ppo
    cfg.lr, cfg.rms_alpha, cfg.rms_eps, cfg.weight_decay, cfg.warmup_steps = 0.004, 0.9, 0.01, 0.001, 4
    p = torch.nn.Parameter(torch.zeros(2))
    opt, sched = make_optimizer([p], cfg)
    g = opt.param_groups[0]
    assert (g["alpha"], g["eps"], g["weight_decay"]) == (0.9, 0.01, 0.001)
    lrs = []
    for _ in range(5):
        lrs.append(opt.param_groups[0]["lr"])
        opt.step()
        sched.step()
    assert lrs == pytest.approx([0.001, 0.002, 0.003, 0.004, 0.004])  # lr * min(1, (s + 1) / 4)
    cfg.warmup_steps = 0
    opt, _ = make_optimizer([p], cfg)
    assert opt.param_groups[0]["lr"] == pytest.approx(0.004)  # no warm-up: the full rate at once


def test_policy_forward_gathers_each_steps_goal():
    """A navigation batch carries G goal views per episode and goal_id per step: the policy sees, at step t, the
    view of goal goal_id[t] (and its g features). It runs its CNN once per goal, not once per step: the outputs and
    every gradient equal those of the per-step goal views."""
    cfg = preset("tiny")
    cfg.policy.see_g = True
    torch.manual_seed(0)
    pol = make_policy("navigate", cfg, mem_dim=8).eval()
    b = _batch(cfg, T=4)
    gen = torch.Generator().manual_seed(3)
    b["goal_images"] = torch.randint(0, 255, (2, 3, cfg.env.height, cfg.env.width, 3), dtype=torch.uint8,
                                     generator=gen)
    b["goal_feats"] = torch.randn(2, 3, 8, generator=gen)
    b["feat"] = torch.randn(2, 4, 8, generator=gen)
    b["goal_id"] = torch.tensor([[0, 0, 2, 1], [1, 1, 1, 0]])
    gid = b["goal_id"]
    goal = torch.stack([b["goal_images"][e, gid[e]] for e in range(2)])
    goal_feat = torch.stack([b["goal_feats"][e, gid[e]] for e in range(2)])

    def grads(out):
        pol.zero_grad()
        (out[0].square().sum() + out[1].sum()).backward()
        return {n: p.grad.clone() for n, p in pol.named_parameters() if p.grad is not None}

    want = pol(b["obs"], b["t"], b["mem"], b["mem_step"], goal, b["feat"], goal_feat)
    got = policy_forward(pol, b)
    assert torch.allclose(got[0], want[0], atol=1e-5) and torch.allclose(got[1], want[1], atol=1e-5)
    g_want, g_got = grads(want), grads(got)
    assert g_want.keys() == g_got.keys() and any("cnn" in n for n in g_got)
    for n in g_want:
        assert torch.allclose(g_got[n], g_want[n], atol=1e-5, rtol=1e-4), n
    with torch.no_grad():
        other = policy_forward(pol, {**b, "goal_id": torch.zeros_like(gid)})
    assert not torch.allclose(other[0], got[0])  # the goal matters

    calls = []
    hook = pol.cnn.register_forward_hook(lambda m, i, o: calls.append(i[0].shape[0]))
    with torch.no_grad():
        policy_forward(pol, b)
    hook.remove()
    assert calls == [2 * 4, 2 * 3]  # the views of the 8 steps, then the 6 goals (not 8 goal views)


def _lr0(cfg, epochs=1, minibatches=1):
    cfg.ppo.epochs, cfg.ppo.minibatches, cfg.ppo.lr = epochs, minibatches, 0.0
    return cfg


def _scored_batch():
    """The tiny preset at lr 0, a fresh exploration policy and a batch whose logp and values are that policy's."""
    cfg = _lr0(preset("tiny"))
    torch.manual_seed(0)
    pol = make_policy("explore", cfg, mem_dim=8).eval()
    b = _batch(cfg)
    with torch.no_grad():
        logits, values = policy_forward(pol, b)
        b["logp"], b["values"] = torch.distributions.Categorical(logits=logits).log_prob(b["actions"]), values
    return cfg, pol, b


def test_update_statistics_are_means_over_steps_and_report_the_rate():
    cfg, pol, b = _scored_batch()
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    one = ppo_update(pol, opt, sched, b, cfg.ppo, torch.Generator().manual_seed(0))
    cfg = _lr0(cfg, epochs=3)
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    three = ppo_update(pol, opt, sched, b, cfg.ppo, torch.Generator().manual_seed(0))
    assert three["losses/value"] == pytest.approx(one["losses/value"], rel=1e-5)  # lr 0: three equal steps, their mean
    assert three["losses/explained_variance"] == pytest.approx(
        _explained_variance(b["values"], gae(b["rewards"], b["values"], b["dones"], b["last_value"], cfg.ppo.gamma,
                                             cfg.ppo.gae_lambda)[1], b["valid"]))
    cfg.ppo.lr, cfg.ppo.warmup_steps, cfg.ppo.epochs = 0.01, 10, 2
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    assert ppo_update(pol, opt, sched, b, cfg.ppo)["charts/lr"] == pytest.approx(0.01 * 3 / 10)  # after 2 steps


def test_ppo_update_bootstraps_an_unfinished_last_step_from_last_value():
    cfg = _lr0(preset("tiny"))
    torch.manual_seed(0)
    pol = make_policy("explore", cfg, mem_dim=8).eval()
    b = _batch(cfg)
    stats = []
    for lv in (0.0, 50.0):
        opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
        stats.append(ppo_update(pol, opt, sched, {**b, "last_value": torch.full((2,), lv)}, cfg.ppo)["losses/value"])
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    no_key = {k: v for k, v in b.items() if k != "last_value"}
    assert ppo_update(pol, opt, sched, no_key, cfg.ppo)["losses/value"] == pytest.approx(stats[0])  # default 0
    assert stats[1] > stats[0] + 1.0


def test_minibatches_follow_the_given_generator():
    cfg = preset("tiny")
    cfg.ppo.epochs, cfg.ppo.minibatches, cfg.ppo.lr, cfg.ppo.warmup_steps = 1, 2, 1e-3, 1
    results = []
    for global_seed in (1, 2):
        torch.manual_seed(0)
        pol = make_policy("explore", cfg, mem_dim=8).eval()
        opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
        b = _batch(cfg)
        torch.manual_seed(global_seed)  # the global generator differs; the given one is the same
        ppo_update(pol, opt, sched, b, cfg.ppo, torch.Generator().manual_seed(5))
        results.append(torch.cat([p.detach().flatten() for p in pol.parameters()]))
    assert torch.equal(results[0], results[1])


def test_update_reports_the_gradient_norm_before_clipping():
    cfg, pol, b = _scored_batch()
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    # the norm of the one step's whole gradient, taken by hand
    adv, ret = gae(b["rewards"], b["values"], b["dones"], b["last_value"], cfg.ppo.gamma, cfg.ppo.gae_lambda)
    logits, value = policy_forward(pol, b)
    dist = torch.distributions.Categorical(logits=logits)
    loss = ppo_loss(dist.log_prob(b["actions"]), b["logp"], normalise_advantages(adv, b["valid"]), value, ret,
                    dist.entropy(), b["valid"], cfg.ppo.clip, cfg.ppo.value_coef, cfg.ppo.entropy_coef)
    pol.zero_grad()
    loss.total.backward()
    norm = float(torch.cat([p.grad.flatten() for p in pol.parameters() if p.grad is not None]).norm())
    cfg.ppo.max_grad_norm = norm * 2
    out = ppo_update(pol, opt, sched, b, cfg.ppo, torch.Generator().manual_seed(0))
    assert out["losses/grad_norm"] == pytest.approx(norm, rel=1e-4)
    assert out["losses/grad_clipped"] == 0.0
    cfg.ppo.max_grad_norm = norm / 2  # the clip acts; what is reported is still the norm before it
    out = ppo_update(pol, opt, sched, b, cfg.ppo, torch.Generator().manual_seed(0))
    assert out["losses/grad_norm"] == pytest.approx(norm, rel=1e-4)
    assert out["losses/grad_clipped"] == 1.0


def test_running_moments_merge_batches_as_one():
    """Three batches merged one by one give the mean and unbiased variance of all their values together."""
    parts = [torch.tensor([1.0, 2.0, 4.0]), torch.tensor([10.0]), torch.tensor([-3.0, 0.5])]
    m = RunningMoments()
    assert m.std == 1.0  # nothing seen yet
    for x in parts:
        m.update(x)
    m.update(torch.tensor([]))  # an empty batch changes nothing
    allx = torch.cat(parts).double()
    assert m.count == 6 and m.mean == pytest.approx(float(allx.mean()))
    assert m.std == pytest.approx(float(allx.std()))  # 4.53...: the merged spread, not the last batch's
    assert RunningMoments(*m.state()).std == pytest.approx(m.std)  # its state restores it (checkpoints)


def test_running_scale_keeps_a_quiet_batch_small():
    """After a batch with spread 10, a batch with spread 0.01 keeps about a thousandth of its size under
    'running', while 'batch' blows it up to unit spread."""
    valid = torch.ones(4, dtype=torch.bool)
    loud, quiet = torch.tensor([-10.0, 10.0, -10.0, 10.0]), torch.tensor([0.01, -0.01, 0.01, -0.01])
    m = RunningMoments()
    scale_advantages(loud, valid, "running", m)
    out = scale_advantages(quiet + 5.0, valid, "running", m)  # centred on its own mean either way
    assert out.abs().max() < 0.01 and out.mean().abs() < 1e-6
    assert float(normalise_advantages(quiet, valid).std()) == pytest.approx(1.0)
    assert float(scale_advantages(quiet, valid, "batch", None).std()) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="running"):
        scale_advantages(quiet, valid, "running", None)


def _no_reward_kl(mode: str) -> float:
    """The KL of an update on a batch without reward (the critic's small errors only), after an update on a
    rewarded batch with the same optimiser; the surrogate alone (no value loss, no entropy bonus, whose gradients
    do not depend on the advantages)."""
    cfg = preset("tiny")
    cfg.ppo.adv_norm, cfg.ppo.epochs, cfg.ppo.minibatches, cfg.ppo.lr, cfg.ppo.warmup_steps = mode, 2, 1, 1e-3, 1
    cfg.ppo.value_coef = cfg.ppo.entropy_coef = 0.0
    torch.manual_seed(0)
    pol = make_policy("explore", cfg, mem_dim=8)
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    moments = RunningMoments()

    def scored(b):
        with torch.no_grad():
            logits, values = policy_forward(pol, b)
            b["logp"] = torch.distributions.Categorical(logits=logits).log_prob(b["actions"])
        return b

    rewarded = _batch(cfg)
    rewarded["rewards"] = 10.0 * (rewarded["actions"] == 1).float()
    ppo_update(pol, opt, sched, scored(rewarded), cfg.ppo, torch.Generator().manual_seed(0), moments)
    quiet = _batch(cfg)
    quiet["rewards"] = torch.zeros_like(quiet["rewards"])
    quiet["values"] = 1e-3 * torch.randn(quiet["values"].shape, generator=torch.Generator().manual_seed(2))
    return ppo_update(pol, opt, sched, scored(quiet), cfg.ppo, torch.Generator().manual_seed(0),
                      moments)["losses/approx_kl"]


def test_running_scale_makes_a_small_step_on_a_batch_without_reward():
    """The reason for ppo.adv_norm = running: with per-batch z-scores, noise moves the policy as much as a reward
    does; with the stage's running spread it moves it far less."""
    batch_kl, running_kl = _no_reward_kl("batch"), _no_reward_kl("running")
    assert batch_kl > 1e-6
    assert running_kl < batch_kl / 20


def _slow_hindsight_room(dones, valid, horizon):
    """By the definition: how many later steps of t's goal segment a hindsight goal may be drawn from."""
    E, T = dones.shape
    room = torch.zeros(E, T, dtype=torch.long)
    for e in range(E):
        for t in range(T):
            end = next((s for s in range(t, T) if dones[e, s]), T - 1)
            room[e, t] = min(horizon, end - t)
    return room


def test_hindsight_goals_stay_in_their_segment_and_cover_the_horizon():
    """u - t is in 1..min(horizon, steps left in t's goal segment), never past a done (an arrival or a respawn:
    the path from x_t to x_u has no jump), and every such distance is drawn; steps with no later step in their
    segment, invalid steps and steps whose u would be invalid are masked."""
    g = torch.Generator().manual_seed(0)
    dones = torch.zeros(3, 40, dtype=torch.bool)
    dones[0, [4, 5, 30]] = True
    dones[1, 39] = True
    dones[2, 10] = True  # row 2 then runs to the end with no done (only hand-made batches do)
    valid = torch.ones(3, 40, dtype=torch.bool)
    valid[1, 20] = False
    room = _slow_hindsight_room(dones, valid, horizon=7)
    seen = set()
    for _ in range(200):
        u, mask = hindsight_goals(dones, valid, 7, g)
        t = torch.arange(40)[None].expand(3, 40)
        k = u - t
        assert bool((k[mask] >= 1).all()) and bool((k[mask] <= room[mask]).all())
        assert bool((u[~mask] == t[~mask]).all())
        rows = torch.arange(3)[:, None]
        assert bool(valid[rows, u][mask].all()) and not bool((mask & ~(valid & (room >= 1))).any())
        window_valid = torch.tensor([[bool(valid[e, tt + 1:tt + 1 + room[e, tt]].all()) for tt in range(40)]
                                     for e in range(3)])
        assert bool(mask[valid & (room >= 1) & window_valid].all())  # masked only for a reason
        seen |= {(int(e), int(kk)) for e, kk in zip(*torch.where(mask)) for kk in [k[e, kk]]}
    assert not mask[0, 4] and not mask[0, 5] and not mask[0, 30] and not mask[1, 20] and not mask[1, 39]
    assert {kk for e, kk in seen if e == 1} == set(range(1, 8))  # the whole horizon is drawn


def _goal_shows_the_action_batch(cfg, E=8, T=24):
    """A navigation batch where the view after step t is coloured by the action taken at t (red, green, blue) and
    no reward is paid: the one-step hindsight goal x_{t+1} tells the action, the true goal and the reward do not."""
    g = torch.Generator().manual_seed(2)
    H, W = cfg.env.height, cfg.env.width
    actions = torch.randint(0, 3, (E, T), generator=g)
    obs = torch.zeros(E, T, H, W, 3, dtype=torch.uint8)
    obs[:, 0] = 128
    for t in range(1, T):
        obs[torch.arange(E), t, :, :, actions[:, t - 1]] = 255
    b = {"obs": obs, "actions": actions, "logp": torch.full((E, T), -math.log(3)), "values": torch.zeros(E, T),
         "rewards": torch.zeros(E, T), "dones": torch.zeros(E, T, dtype=torch.bool),
         "valid": torch.ones(E, T, dtype=torch.bool), "t": torch.arange(T).repeat(E, 1), "last_value": torch.zeros(E),
         "mem": torch.zeros(E, 1, 8), "mem_step": torch.full((E, 1), -1),
         "goal_images": torch.randint(0, 255, (E, 1, H, W, 3), dtype=torch.uint8, generator=g),
         "goal_id": torch.zeros(E, T, dtype=torch.long)}
    b["dones"][:, -1] = True
    return b


@pytest.mark.parametrize("kind", ["navigate", "navigate_ff"])
def test_hindsight_loss_teaches_the_goal_and_is_off_at_zero(kind):
    """With ppo.hindsight_coef > 0 the navigation policy learns, from its own steps alone, to take the action that
    leads to the view it is given as goal; at 0 the same updates leave that unlearnt."""
    accs = {}
    for coef in (0.0, 1.0):
        cfg = preset("tiny")
        cfg.policy.dropout = 0.0
        cfg.ppo.epochs, cfg.ppo.minibatches, cfg.ppo.lr, cfg.ppo.warmup_steps = 4, 2, 3e-3, 1
        cfg.ppo.hindsight_coef, cfg.ppo.hindsight_horizon = coef, 1
        torch.manual_seed(0)
        pol = make_policy(kind, cfg, mem_dim=8)
        b = _goal_shows_the_action_batch(cfg)
        opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
        for _ in range(15):
            stats = ppo_update(pol, opt, sched, b, cfg.ppo, torch.Generator().manual_seed(0))
        assert ("losses/hindsight" in stats) == (coef > 0)
        u, mask = hindsight_goals(b["dones"], b["valid"], 1)
        with torch.no_grad():
            _, acc = hindsight_loss(pol.eval(), {**b, "hind_u": u, "hind_mask": mask})
        accs[coef] = float(acc)
    assert accs[1.0] > 0.9 and accs[0.0] < 0.6, accs


def test_reference_kl_hand_worked_and_masked():
    """KL(p || q) for p = (1/2, 1/2, 0+), q = (1/4, 1/4, 1/2): 2 * 1/2 * log 2 = log 2; an invalid step counts not."""
    logits = torch.log(torch.tensor([[[0.5, 0.5, 1e-12], [1 / 3, 1 / 3, 1 / 3]]]))
    ref = torch.log(torch.tensor([[[0.25, 0.25, 0.5], [0.9, 0.05, 0.05]]]))
    kl = reference_kl(logits, ref, torch.tensor([[True, False]]))
    assert float(kl) == pytest.approx(math.log(2), abs=1e-6)
    assert float(reference_kl(ref, ref, torch.ones(1, 2, dtype=torch.bool))) == pytest.approx(0.0, abs=1e-7)


def test_explorer_kl_holds_the_navigator_near_the_explorer():
    """A navigation policy that starts as the explorer and is paid for action 1 everywhere moves away from the
    explorer; with ppo.explorer_kl_coef it moves less, and the penalty is reported (off: not reported)."""
    from selfnav.agent.nets import warm_start_navigation

    kls = {}
    for coef in (0.0, 3.0):
        cfg = preset("tiny")
        cfg.policy.dropout = 0.0
        cfg.ppo.epochs, cfg.ppo.minibatches, cfg.ppo.lr, cfg.ppo.warmup_steps = 4, 1, 3e-3, 1
        cfg.ppo.explorer_kl_coef = coef
        torch.manual_seed(0)
        explorer = make_policy("explore", cfg, mem_dim=8)
        nav = make_policy("navigate", cfg, mem_dim=8)
        warm_start_navigation(nav, explorer, whole=True)
        b = _batch(cfg)
        b["goal_images"] = torch.randint(0, 255, (2, 1, cfg.env.height, cfg.env.width, 3), dtype=torch.uint8)
        b["goal_id"] = torch.zeros(2, 10, dtype=torch.long)
        b["actions"][:] = torch.tensor([1, 0, 2, 1, 1, 0, 2, 1, 1, 1])
        b["rewards"] = (b["actions"] == 1).float() * 2 - 1
        b["dones"][:] = True
        with torch.no_grad():
            logits, values = policy_forward(nav.eval(), b)
            b["logp"] = torch.distributions.Categorical(logits=logits).log_prob(b["actions"])
            b["values"] = values
            assert float(reference_kl(logits, policy_forward(explorer.eval(), b)[0], b["valid"])) < 1e-6
        opt, sched = make_optimizer(nav.parameters(), cfg.ppo)
        for _ in range(5):
            stats = ppo_update(nav, opt, sched, b, cfg.ppo, torch.Generator().manual_seed(0), reference=explorer)
        assert ("losses/explorer_kl" in stats) == (coef > 0)
        with torch.no_grad():
            kls[coef] = float(reference_kl(policy_forward(nav, b)[0], policy_forward(explorer, b)[0], b["valid"]))
    assert kls[0.0] > 0.01 and kls[3.0] < 0.5 * kls[0.0], kls


def test_distance_loss_hand_worked_and_masked():
    """Huber against log(1 + min(d, 20)) over the valid steps with a known d: targets 0 and 1 for d = 0 and e - 1,
    errors 0.5 (0.5 * 0.5^2 = 0.125) and 2 (2 - 0.5 = 1.5); the steps with no path (-1, inf) and the invalid step
    count not."""
    pred = torch.tensor([[0.5, 3.0, 9.0, 9.0, 9.0]])
    dist = torch.tensor([[0.0, math.e - 1, -1.0, math.inf, 30.0]])
    valid = torch.tensor([[True, True, True, True, False]])
    loss, known, explained = distance_loss(pred, dist, valid)
    assert float(loss) == pytest.approx((0.125 + 1.5) / 2)
    assert float(known) == pytest.approx(2 / 4)
    # targets 0, 1 against 0.5, 3: errors -0.5, -2, Var 1.125 against the targets' 0.5
    assert explained == pytest.approx(1 - 1.125 / 0.5)
    assert float(distance_target(torch.tensor(30.0))) == pytest.approx(math.log(21.0))  # far is far


@pytest.mark.parametrize("kind", ["navigate", "navigate_ff"])
def test_distance_head_learns_the_goal_distance_and_is_off_at_zero(kind):
    """With ppo.distance_coef > 0 the navigation policy's distance head learns a distance its input tells (here the
    view's brightness, unrelated to the reward); at 0 the policy has no head and the update reports no such loss."""
    cfg = preset("tiny")
    cfg.policy.dropout = 0.0
    cfg.ppo.epochs, cfg.ppo.minibatches, cfg.ppo.lr, cfg.ppo.warmup_steps = 4, 2, 3e-3, 1
    b = _goal_shows_the_action_batch(cfg)
    level = torch.randint(0, 6, b["obs"].shape[:2], generator=torch.Generator().manual_seed(3))
    b["obs"] = (level * 40)[..., None, None, None].expand_as(b["obs"]).to(torch.uint8)
    b["goal_dist"] = level.float() * 2  # 0..10 edges, told by the view's brightness
    b["goal_dist"][:, 5] = -1.0  # no path: left out
    torch.manual_seed(0)
    off = make_policy(kind, cfg, mem_dim=8)
    assert off.dist is None
    assert "losses/distance" not in ppo_update(off, *make_optimizer(off.parameters(), cfg.ppo), b, cfg.ppo)
    cfg.ppo.distance_coef = 1.0
    pol = make_policy(kind, cfg, mem_dim=8)
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    losses = []
    for _ in range(15):
        stats = ppo_update(pol, opt, sched, b, cfg.ppo, torch.Generator().manual_seed(0))
        losses.append(stats["losses/distance"])
    assert stats["losses/distance_known"] == pytest.approx(23 / 24)
    assert stats["losses/distance_explained"] > 0.9
    with torch.no_grad():
        pred = policy_forward(pol.eval(), b, with_distance=True)[2]
    err = (pred - distance_target(b["goal_dist"]))[:, [t for t in range(24) if t != 5]].abs()
    assert losses[-1] < 0.1 * losses[0] and float(err.mean()) < 0.2, (losses[0], losses[-1], float(err.mean()))
