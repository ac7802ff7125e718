import pytest
import torch

from selfnav.agent.config import preset
from selfnav.agent.nets import make_policy
from selfnav.learner.ppo import gae, make_optimizer, policy_forward, ppo_loss, ppo_update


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
