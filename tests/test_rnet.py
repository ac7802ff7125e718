import numpy as np
import pytest
import torch

from agent.config import preset
from agent.nets import ReachabilityNet
from learner.rnet import predict_pairs, roc_auc, sample_pairs, train_rnet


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


def test_r_learns_a_synthetic_walk():
    """Frames of a 1-d walk painted by position: R must learn near versus far from pixels alone."""
    rng = np.random.default_rng(0)
    pos = np.cumsum(rng.choice([-1, 1], 600)).astype(float)
    frames = np.zeros((600, 32, 32, 3), np.uint8)
    for t, x in enumerate(pos):
        frames[t, :, :, 0] = int(128 + 127 * np.sin(x / 4))
        frames[t, :, :, 1] = int(128 + 127 * np.cos(x / 4))
        frames[t, :, :, 2] = int(np.clip(128 + 3 * x, 0, 255))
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
