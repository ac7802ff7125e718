"""How big each PPO loss term's gradient is in a navigation update, and how often max_grad_norm clips it (session 9).

`python docs/results/nav_dev_h2/grad_terms.py RUN [--trained] [--batches N]` collects N navigation batches in this
process with RUN's R and exploration policy (RUN/checkpoints/final.pt, its config: method, rewards, goals) and a
fresh navigation policy (--trained: RUN's trained one), then, on each of a batch's PPO minibatches as `ppo_update`
forms them, takes the gradient of the policy term, of value_coef x the value term and of the entropy term apart.
It prints their norms, the cosine of the policy and value gradients, and the total norm against max_grad_norm.
"""
import argparse
import json
import os
import tempfile

import numpy as np
import torch

from selfnav.actors.core import ActorCore
from selfnav.agent.config import Config
from selfnav.evaluation.agents import run_house
from selfnav.learner.core import LearnerCore
from selfnav.learner.ppo import gae, normalise_advantages, policy_forward, ppo_loss


def grads(policy, loss) -> torch.Tensor:
    policy.zero_grad(set_to_none=True)
    loss.backward(retain_graph=True)
    return torch.cat([(p.grad if p.grad is not None else torch.zeros_like(p)).flatten() for p in policy.parameters()])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--trained", action="store_true")
    ap.add_argument("--batches", type=int, default=2)
    a = ap.parse_args()
    torch.set_num_threads(1)
    path = os.path.join(a.run, "checkpoints", "final.pt")
    ck = torch.load(path, weights_only=True, map_location="cpu")
    cfg = Config.from_dict(ck["config"])
    core = LearnerCore(cfg, "diag", tempfile.mkdtemp(), seed=0, log=lambda *_: None)
    core.init_from(path, "navigate")
    if a.trained:
        core.models["navigate"].load_state_dict(ck["models"]["navigate"])
    actor = ActorCore(cfg, run_house(a.run), "diag", "a0", seed=7)
    for m in core.current_weights() + [core.control()]:
        actor.apply(m)
    pp, policy, rows = cfg.ppo, core.models["navigate"], []
    E = pp.episodes_per_batch
    for b in range(a.batches):
        while len(core.episodes) < E:
            for m in actor.collect():
                core.handle(m)
        eps, core.episodes = core.episodes[:E], core.episodes[E:]
        batch, _ = core.make_batch(eps, core.versions["navigate"])
        adv, ret = gae(batch["rewards"], batch["values"], batch["dones"], batch.get("last_value",
                       torch.zeros(E)), pp.gamma, pp.gae_lambda)
        data = {**batch, "adv": normalise_advantages(adv, batch["valid"]), "ret": ret}
        policy.eval()
        for chunk in torch.chunk(torch.arange(E), min(pp.minibatches, E)):
            mb = {k: v[chunk] for k, v in data.items() if isinstance(v, torch.Tensor) and v.dim() > 0}
            logits, value = policy_forward(policy, mb)
            dist = torch.distributions.Categorical(logits=logits)
            L = ppo_loss(dist.log_prob(mb["actions"]), mb["logp"], mb["adv"], value, mb["ret"], dist.entropy(),
                         mb["valid"], pp.clip, pp.value_coef, pp.entropy_coef)
            gp, gv = grads(policy, L.policy), grads(policy, pp.value_coef * L.value)
            ge = grads(policy, -pp.entropy_coef * L.entropy)
            total = float((gp + gv + ge).norm())
            rows.append({"batch": b, "policy": float(gp.norm()), "value": float(gv.norm()), "entropy": float(ge.norm()),
                         "cos_policy_value": float(torch.nn.functional.cosine_similarity(gp, gv, dim=0)),
                         "total": total, "clip_scale": min(1.0, pp.max_grad_norm / total),
                         "reward_sum": float(mb["rewards"][mb["valid"]].sum()),
                         "return_std": float(mb["ret"][mb["valid"]].std())})
            print(json.dumps({k: round(v, 4) if isinstance(v, float) else v for k, v in rows[-1].items()}), flush=True)
    med = {k: float(np.median([r[k] for r in rows])) for k in rows[0] if k != "batch"}
    print("median:", json.dumps({k: round(v, 4) for k, v in med.items()}))


if __name__ == "__main__":
    main()
