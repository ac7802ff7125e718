import copy

import pytest
import torch

from selfnav.agent.config import preset
from selfnav.agent.nets import InferenceG, PolicyCNN, ReachabilityNet, ResNet18, make_policy, to_chw


def test_resnet18_is_resnet18():
    net = ResNet18(1.0)
    assert net.out_dim == 512
    assert sum(p.numel() for p in net.parameters()) == 11_176_512  # torchvision's resnet18 without its fc layer
    assert net(torch.zeros(2, 3, 120, 160)).shape == (2, 512)


def test_split_first_layer_equals_concatenated_mlp():
    torch.manual_seed(0)
    r = ReachabilityNet(0.125, 32)
    gi, gj = torch.randn(5, r.feat_dim), torch.randn(5, r.feat_dim)
    w = torch.cat([r.f_a.weight, r.f_b.weight], 1)  # f's first layer acting on [g_i; g_j]
    h = torch.nn.functional.linear(torch.cat([gi, gj], 1), w, r.f_a.bias)
    ref = r.f_rest(h).squeeze(-1)
    assert torch.allclose(r.f(gi, gj), ref, atol=1e-6)


def test_policy_cnn_shapes():
    assert PolicyCNN(120, 160).out_dim == 128  # the paper's CNN reduces 160x120 to 128 x 1 x 1
    assert PolicyCNN(64, 64).out_dim > 0 and PolicyCNN(32, 32).out_dim > 0


def test_policy_cnn_computes_its_padded_one_position_layer_as_the_convolution_does():
    """At 64x64 the last layer's 5x5 kernel sees a 2x2 map padded to 6x6; PolicyCNN computes it as a product with the
    kernel's taps on the real input. Output and every gradient match the padded convolution run as nn.Conv2d."""
    torch.manual_seed(0)
    cnn = PolicyCNN(64, 64)
    assert cnn._single == {4: (2, 2)}  # the third conv, on a 2x2 map
    assert PolicyCNN(120, 160)._single == {}  # the paper's 160x120: no padding, the plain convolutions
    x = torch.randint(0, 255, (6, 64, 64, 3), dtype=torch.uint8)
    fast = cnn(x)
    ref = cnn.net(to_chw(x))  # nn.Sequential calls each Conv2d itself, padding included
    assert fast.shape == ref.shape == (6, cnn.out_dim)
    assert torch.allclose(fast, ref, atol=1e-5)
    up = torch.randn_like(ref)
    g_fast = torch.autograd.grad(fast, list(cnn.parameters()), up)
    g_ref = torch.autograd.grad(ref, list(cnn.parameters()), up)
    for a, b in zip(g_fast, g_ref):
        assert torch.allclose(a, b, atol=1e-4, rtol=1e-4)


def _episode(cfg, T=12, J=5, D=16, seed=0):
    g = torch.Generator().manual_seed(seed)
    obs = torch.randint(0, 255, (1, T, cfg.env.height, cfg.env.width, 3), dtype=torch.uint8, generator=g)
    mem = torch.randn(1, J, D, generator=g)
    mem_step = torch.tensor([[0, 2, 5, 7, 11]])
    t = torch.arange(T)[None]
    return obs, t, mem, mem_step


def test_memory_mask_batch_equals_step_by_step():
    """One pass with the episode's final memory and a per-step mask equals re-running with M_{t-1} at each step."""
    cfg = preset("tiny")
    torch.manual_seed(0)
    pol = make_policy("explore", cfg, mem_dim=16).eval()
    obs, t, mem, mem_step = _episode(cfg)
    logits, value = pol(obs, t, mem, mem_step)
    for s in range(obs.shape[1]):
        keep = mem_step[0] < s
        l1, v1 = pol(obs[:, s:s + 1], t[:, s:s + 1], mem[:, keep], mem_step[:, keep])
        assert torch.allclose(l1[0, 0], logits[0, s], atol=1e-5)
        assert torch.allclose(v1[0, 0], value[0, s], atol=1e-5)


def test_future_entries_do_not_leak():
    cfg = preset("tiny")
    pol = make_policy("navigate", cfg, mem_dim=16).eval()
    obs, t, mem, mem_step = _episode(cfg)
    goal = obs.flip(1)
    a, _ = pol(obs, t, mem, mem_step, goal)
    mem2 = mem.clone()
    mem2[0, 4] += 100.0  # inserted at step 11: only step 12+ may see it
    b, _ = pol(obs, t, mem2, mem_step, goal)
    assert torch.allclose(a, b)
    mem2[0, 0] += 100.0  # inserted at step 0: steps 1.. see it
    c, _ = pol(obs, t, mem2, mem_step, goal)
    assert torch.allclose(a[0, 0], c[0, 0]) and not torch.allclose(a[0, 1:], c[0, 1:])


def test_variants_and_gradients():
    cfg = preset("tiny")
    obs, t, mem, mem_step = _episode(cfg)
    for kind in ("explore", "navigate", "explore_nomem", "navigate_ff"):
        pol = make_policy(kind, cfg, mem_dim=16)
        logits, value = pol(obs, t, mem, mem_step, obs if "nav" in kind else None)
        assert logits.shape == (1, 12, 3) and value.shape == (1, 12)
        (logits.sum() + value.sum()).backward()
        assert pol.cnn.net[0].weight.grad.abs().sum() > 0
        if hasattr(pol, "att"):
            assert pol.att.mem_in.weight.grad.abs().sum() > 0  # the memory reaches the output


def _feat(E, T, D, seed):
    return torch.randn(E, T, D, generator=torch.Generator().manual_seed(seed))


def test_a_warm_started_navigation_policy_acts_as_the_explorer_until_it_learns():
    """stages.nav_init=explore: before any update the navigation policy's logits are the explorer's whatever the
    goal (with the g features too); its value head is its own; gradients still reach the goal's input weights."""
    from selfnav.agent.nets import warm_start_navigation
    cfg = preset("tiny")
    obs, t, mem, mem_step = _episode(cfg)
    pairs = [("explore", "navigate", False, False), ("explore", "navigate", True, False),
             ("explore_nomem", "navigate_ff", False, False), ("explore", "navigate", False, True),
             ("explore_nomem", "navigate_ff", True, True)]
    for ek, nk, see_g, compare in pairs:
        cfg.policy.see_g, cfg.policy.goal_compare = see_g, compare
        torch.manual_seed(1)
        exp, nav = make_policy(ek, cfg, mem_dim=16).eval(), make_policy(nk, cfg, mem_dim=16).eval()
        feats = dict(feat=_feat(1, 12, 16, 2), goal_feat=_feat(1, 12, 16, 3)) if see_g else {}
        ref, ref_v = exp(obs, t, mem, mem_step)
        cold, _ = nav(obs, t, mem, mem_step, obs.flip(1), **feats)
        assert not torch.allclose(cold, ref, atol=1e-3)
        assert warm_start_navigation(nav, exp, whole=True)[-1] == "pi"
        for goal in (obs.flip(1), torch.zeros_like(obs)):
            logits, value = nav(obs, t, mem, mem_step, goal, **feats)
            assert torch.allclose(logits, ref, atol=1e-5), (nk, see_g, compare)
        assert not torch.allclose(value, ref_v, atol=1e-3)
        nav.train()
        nav(obs, t, mem, mem_step, obs.flip(1), **feats)[0].sum().backward()
        first = nav.c_in if hasattr(nav, "c_in") else nav.body[0]
        assert first.weight.grad[:, exp.cnn.out_dim:].abs().sum() > 0  # the goal's columns learn
    cfg.policy.see_g = cfg.policy.goal_compare = False


def test_goal_compare_adds_the_views_agreement():
    """policy.goal_compare: c_t is [CNN(x_t), CNN(x*), CNN(x_t) * CNN(x*), |CNN(x_t) - CNN(x*)|]; the episodes'
    distinct goals with goal_id give the same c_t as a goal per step; the explorer is unchanged."""
    from selfnav.agent.nets import policy_input
    cfg = preset("tiny")
    cfg.policy.goal_compare = True
    obs, t, mem, mem_step = _episode(cfg)
    torch.manual_seed(0)
    cnn = PolicyCNN(cfg.env.height, cfg.env.width, cfg.policy.cnn_channels, cfg.policy.cnn_kernels,
                    cfg.policy.cnn_strides)
    C = cnn.out_dim
    goals = torch.stack([obs[0, 3], obs[0, 9]])[None]  # [1, G=2, H, W, 3]
    goal_id = torch.tensor([[0] * 6 + [1] * 6])
    per_step = goals[0, goal_id[0]][None]
    c = policy_input(cnn, obs, per_step, compare=True)
    a, b = cnn(obs.flatten(0, 1)), cnn(per_step.flatten(0, 1))
    assert c.shape == (12, 4 * C)
    assert torch.equal(c[:, :2 * C], torch.cat([a, b], 1))
    assert torch.allclose(c[:, 2 * C:3 * C], a * b) and torch.allclose(c[:, 3 * C:], (a - b).abs())
    assert torch.allclose(policy_input(cnn, obs, goals, goal_id=goal_id, compare=True), c, atol=1e-6)
    assert c[3, 3 * C:].abs().sum() == 0 and c[4, 3 * C:].abs().sum() > 0  # step 3 stands at its goal's view
    assert torch.equal(policy_input(cnn, obs, per_step), c[:, :2 * C])  # off: the paper's input
    for kind, first in (("navigate", "c_in"), ("navigate_ff", "body")):
        pol = make_policy(kind, cfg, mem_dim=16)
        layer = getattr(pol, first) if first == "c_in" else pol.body[0]
        assert layer.in_features == 4 * C
        logits, _ = pol(obs, t, mem, mem_step, per_step)
        logits.sum().backward()
        assert layer.weight.grad[:, 2 * C:].abs().sum() > 0
    assert make_policy("explore", cfg, mem_dim=16).c_in.in_features == C


def test_goal_reach_hands_the_policy_rs_own_agreement_of_the_view_with_the_goal():
    """policy.goal_reach: c_t ends with f's last hidden layer on (g(x_t), g(x*)) and R(x_t, x*) from the R it was
    copied from, per step (goal_id too); the g features themselves stay out of c_t; training the policy moves
    neither the copy nor R, and the copy has no parameter for an optimiser to hold."""
    from selfnav.agent.nets import ReachabilityNet, policy_input, takes_g
    cfg = preset("tiny")
    cfg.policy.goal_reach = True
    torch.manual_seed(0)
    rnet = ReachabilityNet(cfg.rnet.g_width, cfg.rnet.f_hidden)
    D, H = rnet.feat_dim, cfg.rnet.f_hidden
    obs, t, mem, mem_step = _episode(cfg, D=D)
    feat, goals_g = _feat(1, 12, D, 2), _feat(1, 2, D, 3)
    goal_id = torch.tensor([[0] * 5 + [1] * 7])
    per_step_g = goals_g[0, goal_id[0]][None]
    goals = torch.stack([obs[0, 3], obs[0, 9]])[None]
    per_step = goals[0, goal_id[0]][None]
    for kind, first in (("navigate", "c_in"), ("navigate_ff", "body")):
        pol = make_policy(kind, cfg, mem_dim=D)
        assert takes_g(pol) and not pol.g_dim and not list(pol.reach.parameters())
        pol.reach.load_from(rnet)
        C = pol.cnn.out_dim
        layer = getattr(pol, first) if first == "c_in" else pol.body[0]
        assert layer.in_features == 2 * C + H + 1
        c = policy_input(pol.cnn, obs, per_step, feat, per_step_g, reach=pol.reach, show_g=False)
        assert c.shape == (12, 2 * C + H + 1)
        with torch.no_grad():
            r = torch.sigmoid(rnet.f(feat[0], per_step_g[0]))
        assert torch.allclose(c[:, -1], r, atol=1e-6)  # R(x_t, x*) itself
        assert torch.equal(c[:, :2 * C], policy_input(pol.cnn, obs, per_step))  # the paper's input, then R's
        assert torch.allclose(policy_input(pol.cnn, obs, goals, feat, goals_g, goal_id, reach=pol.reach,
                                           show_g=False), c, atol=1e-6)
        before = {k: v.clone() for k, v in pol.reach.state_dict().items()}
        r_before = {k: v.clone() for k, v in rnet.state_dict().items()}
        logits, _ = pol(obs, t, mem, mem_step, goals, feat, goals_g, goal_id)
        logits.sum().backward()
        assert layer.weight.grad[:, 2 * C:].abs().sum() > 0  # the policy learns to read R's columns
        assert all(torch.equal(v, before[k]) for k, v in pol.reach.state_dict().items())
        assert all(torch.equal(v, r_before[k]) for k, v in rnet.state_dict().items())
        with pytest.raises(ValueError, match="goal_reach needs g"):
            pol(obs, t, mem, mem_step, goals, None, None, goal_id)
    assert make_policy("explore", cfg, mem_dim=D).c_in.in_features == pol.cnn.out_dim  # the explorer: no goal
    with pytest.raises(ValueError, match="does not fit"):
        make_policy("navigate", cfg, mem_dim=D).reach.load_from(ReachabilityNet(cfg.rnet.g_width, H * 2))


def test_without_a_whole_warm_start_only_the_cnn_is_shared():
    """stages.nav_init=cnn (and the supervised baseline's feed-forward policy after an SMB explorer): the CNN alone."""
    from selfnav.agent.nets import warm_start_navigation
    cfg = preset("tiny")
    obs, t, mem, mem_step = _episode(cfg)
    torch.manual_seed(1)
    exp = make_policy("explore", cfg, mem_dim=16).eval()
    for nk, whole in (("navigate", False), ("navigate_ff", True)):
        nav = make_policy(nk, cfg, mem_dim=16).eval()
        assert warm_start_navigation(nav, exp, whole=whole) == ["cnn"]
        assert all(torch.equal(a, b) for a, b in zip(nav.cnn.state_dict().values(), exp.cnn.state_dict().values()))
        assert not torch.allclose(nav(obs, t, mem, mem_step, obs)[0], exp(obs, t, mem, mem_step)[0], atol=1e-3)


def test_recent_views_are_seen_within_their_window_only():
    """policy.recent_views=k: step t attends to the views of steps t-k..t-1, and to no other (the SMB's mask is
    unchanged); the batched pass over an episode's own views equals the step-by-step pass over a sliding window."""
    cfg = preset("tiny")
    cfg.policy.recent_views = 3
    torch.manual_seed(0)
    pol = make_policy("navigate", cfg, mem_dim=16).eval()
    assert pol.recent_views == 3 and make_policy("explore", cfg, mem_dim=16).recent_views == 0
    obs, t, mem, mem_step = _episode(cfg)
    goal = obs.flip(1)
    views = _feat(1, 12, 16, 4)
    a, _ = pol(obs, t, mem, mem_step, goal, recent=views, recent_step=t)
    moved = views.clone()
    moved[0, 5] += 10.0  # the view of step 5: seen by steps 6, 7, 8 only
    b, _ = pol(obs, t, mem, mem_step, goal, recent=moved, recent_step=t)
    changed = [s for s in range(12) if not torch.allclose(a[0, s], b[0, s], atol=1e-6)]
    assert changed == [6, 7, 8]
    padded = t.clone()
    padded[0, 5] = -1  # padding is never seen
    c, _ = pol(obs, t, mem, mem_step, goal, recent=moved, recent_step=padded)
    d, _ = pol(obs, t, mem, mem_step, goal, recent=views, recent_step=padded)
    assert torch.allclose(c, d)
    for s in range(12):  # the actor's form: one step, its last k views
        lo = max(0, s - 3)
        keep = mem_step[0] < s
        one, _ = pol(obs[:, s:s + 1], t[:, s:s + 1], mem[:, keep], mem_step[:, keep], goal[:, s:s + 1],
                     recent=views[:, lo:s] if s else torch.zeros(1, 1, 16),
                     recent_step=t[:, lo:s] if s else torch.full((1, 1), -1))
        assert torch.allclose(one[0, 0], a[0, s], atol=1e-5), s
    try:
        pol(obs, t, mem, mem_step, goal)
    except ValueError as e:
        assert "recent" in str(e)
    else:
        raise AssertionError("a policy that attends to its recent views ran without them")


def _rnet_with_bn_stats(seed=0):
    """A small R whose batch norms hold non-trivial statistics and affine weights (fresh ones are the identity)."""
    torch.manual_seed(seed)
    r = ReachabilityNet(0.125, 16)
    for m in r.modules():
        if isinstance(m, torch.nn.BatchNorm2d):
            m.running_mean.normal_()
            m.running_var.uniform_(0.5, 2.0)
            m.weight.data.normal_()
            m.bias.data.normal_()
    return r.eval()


def test_inference_g_equals_eager_g_and_follows_new_weights():
    r = _rnet_with_bn_stats(0)
    fast = InferenceG(r)
    x = torch.randint(0, 255, (3, 32, 32, 3), dtype=torch.uint8, generator=torch.Generator().manual_seed(1))
    with torch.no_grad():
        for batch in (x[:1], x):
            ref = r.embed(batch)
            got = fast(batch)
            assert fast.frozen._fast is not None  # the optimised copy ran, not a silent fall-back to eager g
            assert torch.allclose(got, ref, rtol=1e-4, atol=1e-4 * ref.abs().max().item())
        before = fast(x)
        r.load_state_dict(_rnet_with_bn_stats(7).state_dict())  # new weights, as an actor's broadcast brings
        after, ref = fast(x), r.embed(x)
    assert not torch.allclose(after, before, atol=1e-3)
    assert torch.allclose(after, ref, rtol=1e-4, atol=1e-4 * ref.abs().max().item())


def test_inference_g_is_eager_g_when_training_with_grad_or_disabled():
    r = _rnet_with_bn_stats(0)
    x = torch.randint(0, 255, (2, 32, 32, 3), dtype=torch.uint8, generator=torch.Generator().manual_seed(1))
    with torch.no_grad():
        assert torch.equal(InferenceG(r, enabled=False)(x), r.embed(x))
    got = InferenceG(r)(x)  # grad enabled: eager g, so gradients reach g's weights
    assert got.requires_grad and torch.equal(got, r.embed(x))
    twin = copy.deepcopy(r).train()
    r.train()  # batch norm on the batch's statistics: nothing to fold, so eager g
    with torch.no_grad():
        fast = InferenceG(r)
        assert torch.equal(fast(x), twin.embed(x))
    assert fast.frozen._fast is None


def _cnn_input(n, seed=1):
    return torch.randint(0, 255, (n, 64, 64, 3), dtype=torch.uint8, generator=torch.Generator().manual_seed(seed))


def test_policy_cnn_acts_through_its_frozen_copy_and_follows_new_weights():
    """Without grad in eval mode (acting, evaluating) the policy CNN runs its frozen copy: eager mode's output to float
    rounding at any batch, and, after new weights arrive in place (a broadcast), the new weights' output."""
    torch.manual_seed(0)
    cnn = PolicyCNN(64, 64).eval()
    x = _cnn_input(3)
    with torch.no_grad():
        for batch in (x[:1], x):
            got, ref = cnn(batch), cnn.eager(batch)
            assert cnn.frozen._fast is not None  # the copy ran, not a silent fall-back to eager mode
            assert torch.allclose(got, ref, rtol=1e-5, atol=1e-5 * ref.abs().max().item())
        before = cnn(x)
        torch.manual_seed(7)
        cnn.load_state_dict(PolicyCNN(64, 64).state_dict())
        after, ref = cnn(x), cnn.eager(x)
    assert not torch.allclose(after, before, atol=1e-3)
    assert torch.allclose(after, ref, rtol=1e-5, atol=1e-5 * ref.abs().max().item())


def test_policy_cnn_trains_eagerly_and_its_copy_is_not_state():
    """With grad or in training mode the CNN runs eagerly (gradients reach its weights, the same numbers bit for
    bit); the copy adds nothing to the state dict, and a deep copy or a pickle starts without it."""
    import pickle

    torch.manual_seed(0)
    cnn = PolicyCNN(64, 64).eval()
    x = _cnn_input(2)
    got = cnn(x)
    assert got.requires_grad and torch.equal(got, cnn.eager(x))
    with torch.no_grad():
        cnn(x)  # builds the copy
    assert cnn.frozen._fast is not None
    assert set(cnn.state_dict()) == set(PolicyCNN(64, 64).state_dict())
    for twin in (copy.deepcopy(cnn), pickle.loads(pickle.dumps(cnn))):
        assert twin.frozen._fast is None and twin.frozen.enabled
        with torch.no_grad():
            assert torch.allclose(twin(x), cnn(x), atol=1e-5)
    with torch.no_grad():
        assert torch.equal(cnn.train()(x), cnn.eager(x))
        off = PolicyCNN(64, 64, inference=False).eval()
        off(x)
        assert off.frozen._fast is None


def test_a_policy_acts_through_its_frozen_cnn_as_configured():
    """make_policy builds the CNN with runtime.inference_cnn: the policy's logits match eager mode's to float
    rounding, and false runs it eagerly."""
    cfg = preset("cpu")
    for on in (True, False):
        cfg.runtime.inference_cnn = on
        torch.manual_seed(0)
        pol = make_policy("navigate", cfg, mem_dim=16).eval()
        obs = _cnn_input(2)[:, None]
        t, mem, mem_step = torch.tensor([[3], [3]]), torch.randn(2, 2, 16), torch.tensor([[0, 1], [0, -1]])
        with torch.no_grad():
            logits, _ = pol(obs, t, mem, mem_step, obs.flip(0))
            pol.cnn.frozen.enabled = False
            ref, _ = pol(obs, t, mem, mem_step, obs.flip(0))
        assert (pol.cnn.frozen._fast is not None) == on
        assert torch.allclose(logits, ref, atol=1e-5)
