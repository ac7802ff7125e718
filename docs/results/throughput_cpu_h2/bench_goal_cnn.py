"""The navigation PPO minibatch with the policy CNN run once per goal (goal_id) against once per step (the goal view
gathered per step, as before): `python docs/results/throughput_cpu_h2/bench_goal_cnn.py` prints the ratio."""
import time, torch
from selfnav.agent.config import preset
from selfnav.agent.nets import make_policy
torch.set_num_threads(1)
cfg = preset("cpu")
pol = make_policy("navigate", cfg, mem_dim=128)
E, T, G, J = 2, 300, 4, 12  # one minibatch of the cpu preset: 4 episodes / 2 minibatches
H, W = cfg.env.height, cfg.env.width
obs = torch.randint(0, 255, (E, T, H, W, 3), dtype=torch.uint8)
gi = torch.randint(0, 255, (E, G, H, W, 3), dtype=torch.uint8)
gid = torch.sort(torch.randint(0, G, (E, T)), 1).values
t = torch.arange(T)[None].expand(E, T) + 300
mem, ms = torch.randn(E, J, 128), torch.arange(J)[None].expand(E, J) * 20
rows = torch.arange(E)[:, None]
def old():
    lo, v = pol(obs, t, mem, ms, gi[rows, gid])
    (lo.sum() + v.sum()).backward()
def new():
    lo, v = pol(obs, t, mem, ms, gi, goal_id=gid)
    (lo.sum() + v.sum()).backward()
res = {"old": [], "new": []}
for rep in range(5):
    for name, f in (("old", old), ("new", new)):
        t0 = time.perf_counter(); f(); res[name].append(time.perf_counter() - t0)
import statistics as st
o, n = st.median(res["old"]), st.median(res["new"])
print(f"forward+backward of one navigation minibatch (E={E}, T={T}, G={G}), median of 5: per-step goal views {o*1000:.0f} ms, once per goal {n*1000:.0f} ms, ratio {o/n:.2f}x")
