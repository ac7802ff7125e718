"""One actor alone (no learner), the trained models of runs/enc_paper_h2, house 2: steps/s with runtime.envs_per_actor 2
and 4, alternated twice, 15 s windows: `python docs/results/throughput_cpu_h2/bench_envs_per_actor.py`."""
import torch, json, copy, statistics as st
from selfnav.agent.config import Config
from selfnav.agent.models import build_models
from selfnav.runtime.feed import actor_rate
torch.set_num_threads(1)
ck = torch.load("runs/enc_paper_h2/checkpoints/final.pt", weights_only=True, map_location="cpu")
cfg = Config.from_dict(ck["config"])
models = build_models(cfg)
for k, m in models.items(): m.load_state_dict(ck["models"][k])
house = json.load(open("runs/enc_paper_h2/house.json"))["house"]
res = {}
for rep in range(2):
    for n in (2, 4):
        c = copy.deepcopy(cfg); c.runtime.envs_per_actor = n
        for stage in ("explore", "navigate"):
            r = actor_rate(c, house, stage, models, window=15)
            res.setdefault((n, stage), []).append(r)
            print(rep, n, stage, round(r, 1), flush=True)
for stage in ("explore", "navigate"):
    a, b = st.median(res[(2, stage)]), st.median(res[(4, stage)])
    print(f"{stage}: envs_per_actor 2 {a:.1f} steps/s, 4 {b:.1f} steps/s, ratio {b/a:.2f}")
