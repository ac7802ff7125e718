import numpy as np
import pytest
import torch

from selfnav.agent.config import preset
from selfnav.agent.nets import ReachabilityNet
from selfnav.learner.rnet import (augment_frames, balanced_pair_loss, group_batch, pair_labels, predict_pairs, roc_auc,
                                  rnet_lr, sample_pairs, train_rnet, train_rnet_groups)


def test_sample_pairs_labels_balance_and_order():
    rng = np.random.default_rng(0)
    p = sample_pairs(1000, 4000, k=5, gamma=5, rng=rng)
    gap = np.abs(p[:, 0] - p[:, 1])
    assert ((p[:, 2] == 1) == (gap <= 5)).all()
    assert (gap[p[:, 2] == 1] >= 1).all() and (gap[p[:, 2] == 0] >= 25).all()
    assert p[:, 2].mean() == 0.5
    assert (p[:, 0] < p[:, 1]).mean() == pytest.approx(0.5, abs=0.05)
    assert p[:, :2].min() >= 0 and p[:, :2].max() < 1000
    with pytest.raises(ValueError):
        sample_pairs(20, 10, 5, 5, rng)


def test_roc_auc_hand_worked():
    assert roc_auc([0.1, 0.4, 0.35, 0.8], [0, 0, 1, 1]) == pytest.approx(0.75)
    assert roc_auc([0.5, 0.5], [0, 1]) == pytest.approx(0.5)
    assert roc_auc([1, 2, 3], [0, 1, 1]) == 1.0


def test_pair_labels_hand_worked():
    walk = np.array([0, 0, 0, 0, 1])
    t = np.array([10, 12, 40, 10, 11])
    lab = pair_labels(walk, t, k=5, gamma=5)
    assert lab[0, 1] == lab[1, 0] == 1  # 2 steps apart
    assert lab[0, 2] == lab[2, 1] == 0  # 30 and 28 steps apart >= 25
    assert lab[0, 3] == -1  # the same time step: no label (positives exclude i == j)
    assert lab[0, 4] == lab[4, 1] == -1  # another walk
    assert (np.diag(lab) == -1).all()
    lab2 = pair_labels(np.zeros(2, int), np.array([0, 10]), k=5, gamma=5)
    assert lab2[0, 1] == -1  # between k and gamma * k


def test_group_batch_groups_lie_within_k_of_their_anchor_inside_their_walk():
    rng = np.random.default_rng(0)
    lens = [30, 500, 7]
    walk, t, idx = group_batch(lens, groups=400, per_group=4, k=5, rng=rng)
    assert len(walk) == len(t) == len(idx) == 1600
    starts = np.array([0, 30, 530])
    assert (idx == starts[walk] + t).all()
    assert ((t >= 0) & (t < np.array(lens)[walk])).all()
    for g in range(400):
        w, tt = walk[4 * g:4 * g + 4], t[4 * g:4 * g + 4]
        assert (w == w[0]).all() and (np.abs(tt - tt[0]) <= 5).all() and len(set(tt)) == 4
    assert np.bincount(walk, minlength=3)[1] > np.bincount(walk, minlength=3)[0]  # anchors uniform over frames
    with pytest.raises(ValueError):
        group_batch(lens, 2, per_group=12, k=5, rng=rng)
    lens = [100] * 10
    seen = set()
    for _ in range(30):
        walk, t, idx = group_batch(lens, groups=16, per_group=3, k=5, rng=rng, walks_per_batch=2)
        assert len(set(walk)) <= 2 and (idx == 100 * walk + t).all() and ((t >= 0) & (t < 100)).all()
        seen |= set(walk)
    assert len(seen) == 10  # every walk gets its turn


def test_balanced_pair_loss_weights_classes_equally_and_ignores_unlabelled():
    logits = torch.tensor([[0.0, 2.0], [-1.0, 5.0]])
    labels = torch.tensor([[1, 0], [0, -1]])
    sp = torch.nn.functional.softplus
    expect = (sp(torch.tensor(-0.0)) + (sp(torch.tensor(2.0)) + sp(torch.tensor(-1.0))) / 2) / 2
    assert float(balanced_pair_loss(logits, labels)) == pytest.approx(float(expect))
    only_neg = torch.tensor([[-1, 0], [0, -1]])
    assert float(balanced_pair_loss(logits, only_neg)) == pytest.approx(float((sp(torch.tensor(2.0)) +
                                                                                sp(torch.tensor(-1.0))) / 2))


def test_augment_frames_is_a_shifted_rescaled_copy():
    x = torch.randint(0, 200, (6, 10, 12, 3), dtype=torch.uint8)
    assert augment_frames(x, 0, torch.Generator()) is x
    y = augment_frames(x, 2, torch.Generator().manual_seed(0))
    assert y.shape == x.shape and y.dtype == torch.uint8
    pad = torch.nn.functional.pad(x.permute(0, 3, 1, 2).float(), (2,) * 4, mode="replicate").permute(0, 2, 3, 1)
    for b in range(6):  # some shift and brightness in [0.8, 1.2] reproduce the frame to rounding
        fits = []
        for dy in range(5):
            for dx in range(5):
                src = pad[b, dy:dy + 10, dx:dx + 12]
                scale = float((y[b].float() * src).sum() / (src * src).sum())
                fits.append(((y[b].float() - scale * src).abs().max().item(), scale))
        err, scale = min(fits)
        assert err <= 1.0 and 0.79 <= scale <= 1.21


def painted_walk(rng, n=600):
    """Frames of a 1-d walk painted by position: R must learn near versus far from pixels alone."""
    pos = np.cumsum(rng.choice([-1, 1], n)).astype(float)
    frames = np.zeros((n, 32, 32, 3), np.uint8)
    for t, x in enumerate(pos):
        frames[t, :, :, 0] = int(128 + 127 * np.sin(x / 4))
        frames[t, :, :, 1] = int(128 + 127 * np.cos(x / 4))
        frames[t, :, :, 2] = int(np.clip(128 + 3 * x, 0, 255))
    return frames


def test_r_learns_a_synthetic_walk_with_grouped_pairs():
    """The median over three initialisations: one alone lands anywhere in 0.71-0.87 AUC after training (seeds 0-5
    on one machine; seed 0 alone had passed in earlier sessions), untrained ones 0.50-0.55 (seeds 0-2)."""
    cfg = preset("tiny").rnet
    cfg.sampler, cfg.epochs, cfg.batch, cfg.lr, cfg.group_size = "groups", 12, 64, 0.05, 4
    test = np.concatenate([sample_pairs(300, 500, cfg.k, cfg.gamma, np.random.default_rng(1)),
                           sample_pairs(300, 500, cfg.k, cfg.gamma, np.random.default_rng(2)) + [300, 300, 0]])
    aucs = []
    for seed in range(3):
        rng = np.random.default_rng(0)
        frames = painted_walk(rng)
        torch.manual_seed(seed)
        net = ReachabilityNet(cfg.g_width, 64)
        hist = train_rnet_groups(net, [frames[:300], frames[300:]], cfg, rng)
        assert hist[-1]["loss"] < hist[0]["loss"] and hist[0]["pairs"] > 0
        aucs.append(roc_auc(predict_pairs(net, frames, test), test[:, 2]))
    assert np.median(aucs) > 0.75, aucs


def test_rnet_lr_constant_is_the_paper_and_cosine_decays_from_lr_to_zero():
    cfg = preset("tiny").rnet
    cfg.lr = 0.08
    assert [rnet_lr(cfg, s, 100) for s in (0, 50, 99)] == [0.08] * 3
    cfg.lr_schedule = "cosine"
    lrs = [rnet_lr(cfg, s, 100) for s in range(101)]
    assert lrs[0] == 0.08 and abs(lrs[50] - 0.04) < 1e-12 and lrs[100] == 0.0
    assert all(a > b for a, b in zip(lrs, lrs[1:]))
    cfg.lr_schedule = "step"
    with pytest.raises(ValueError, match="rnet.lr_schedule"):
        rnet_lr(cfg, 0, 10)


@pytest.mark.parametrize("sampler", ["pairs", "groups"])
def test_cosine_schedule_reaches_the_optimiser_and_survives_a_resume(sampler, monkeypatch):
    """Every SGD step's rate follows the schedule over all the epochs' steps, and a run resumed at epoch 3 of 3
    takes the rates that epoch had in the run that was not stopped."""
    import selfnav.learner.rnet as rnet_mod

    frames = painted_walk(np.random.default_rng(0))[:300]
    cfg = preset("tiny").rnet
    cfg.sampler, cfg.epochs, cfg.batch, cfg.lr, cfg.lr_schedule = sampler, 3, 64, 0.05, "cosine"
    pairs = sample_pairs(300, 256, cfg.k, cfg.gamma, np.random.default_rng(1))
    seen = []
    set_lr = rnet_mod._set_lr
    monkeypatch.setattr(rnet_mod, "_set_lr", lambda opt, lr: (seen.append(lr), set_lr(opt, lr)))

    def run(start_epoch):
        seen.clear()
        torch.manual_seed(0)
        net, rng = ReachabilityNet(cfg.g_width, 64), np.random.default_rng(5)
        if sampler == "groups":
            hist = train_rnet_groups(net, [frames], cfg, rng, start_epoch=start_epoch)
        else:
            hist = train_rnet(net, frames, pairs, cfg, rng, start_epoch=start_epoch)
        return list(seen), hist

    whole, hist = run(0)
    assert len(whole) == 12  # 4 steps an epoch: 300 frames / 64, or 256 pairs / 64
    assert whole[0] == cfg.lr and all(a > b for a, b in zip(whole, whole[1:])) and whole[-1] < 0.05 * cfg.lr
    assert [h["lr"] for h in hist] == [whole[3], whole[7], whole[11]]
    resumed, _ = run(2)
    assert resumed == whole[8:]


def test_r_learns_a_synthetic_walk():
    rng = np.random.default_rng(0)
    frames = painted_walk(rng)
    cfg = preset("tiny").rnet
    cfg.epochs, cfg.batch, cfg.lr = 3, 64, 0.05
    torch.manual_seed(0)
    net = ReachabilityNet(cfg.g_width, 64)
    pairs = sample_pairs(600, 3000, cfg.k, cfg.gamma, rng)
    hist = train_rnet(net, frames, pairs, cfg, rng)
    assert hist[-1]["loss"] < hist[0]["loss"]
    test = sample_pairs(600, 1000, cfg.k, cfg.gamma, np.random.default_rng(1))
    auc = roc_auc(predict_pairs(net, frames, test), test[:, 2])
    assert auc > 0.75


class _LineGeometry:
    """Nodes 0..n-1 on a line, 0.5 m apart; the state of a frame is its node (None: off the grid)."""

    def __init__(self, n):
        self.n = n

    def state_node(self, s):
        return s

    def distance_field(self, node):
        return 0.5 * np.abs(np.arange(self.n) - node).astype(float)


def _line_env(states):
    from types import SimpleNamespace

    geo = _LineGeometry(1 + max(s for s in states if s is not None))
    return SimpleNamespace(unwrapped=SimpleNamespace(geometry=geo)), [SimpleNamespace(states=list(states))]


def test_label_ceiling_hand_worked():
    from selfnav.learner.rnet_job import label_ceiling

    env, walks = _line_env([0, 1, 2, 3, 4, 5, None])
    # (i, j, label) and the distance between them: 0.5, 1.0, 2.5, 1.5 (labelled reachable), 0.5 (labelled not),
    # and a frame off the grid (never within any distance)
    pairs = np.array([(0, 1, 1), (0, 2, 1), (0, 5, 0), (1, 4, 1), (2, 3, 0), (0, 6, 0)])
    # rule "d <= thr": thr 0.5 -> 3/6 right, 1.0 -> 4/6, 1.5 .. 2.25 -> 5/6, 2.5 and above -> 4/6; the largest
    # threshold among the best is kept
    assert label_ceiling(env, walks, pairs) == {"pair_accuracy": 5 / 6, "distance_m": 2.25}


def test_geodesic_pairs_are_balanced_and_labelled_by_distance():
    from selfnav.learner.rnet_job import geodesic_pairs

    env, walks = _line_env(list(range(12)))
    gp = geodesic_pairs(env, walks, np.random.default_rng(0), 200, near=1.0, far=3.0, anchors=12)
    assert len(gp) and (gp[:, 2] == 1).sum() == (gp[:, 2] == 0).sum()
    d = 0.5 * np.abs(gp[:, 0] - gp[:, 1])  # by hand: frame i is at node i
    assert np.all(d[gp[:, 2] == 1] <= 1.0) and np.all(d[gp[:, 2] == 1] > 0) and np.all(d[gp[:, 2] == 0] >= 3.0)


def test_label_ceiling_on_a_real_walk():
    from selfnav.learner.rnet_job import collect_walks, label_ceiling, walks_to_pairs

    cfg = preset("tiny")
    env, walks = collect_walks(3, cfg, 1, 300, seed=0, quiet=True)
    rng = np.random.default_rng(0)
    _, tp = walks_to_pairs(walks, cfg, 400, rng)
    c = label_ceiling(env, walks, tp)
    # positives are <= k = 5 steps apart (at most 5 forward moves of 1 m); negatives >= 25 steps, which a random
    # walk in a small house often undoes: the ceiling is well above chance and below 1
    assert 0.6 < c["pair_accuracy"] < 1.0 and 0.25 <= c["distance_m"] <= 6.0
    env.close()
