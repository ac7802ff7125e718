"""g and the policy CNN (cpu preset, untrained weights) by batch size, one thread: `python docs/results/throughput_cpu_h2/bench_batch.py`."""
import torch, time, statistics as st
from selfnav.agent.config import preset
from selfnav.agent.models import build_models
torch.set_num_threads(1)
cfg = preset("cpu"); m = build_models(cfg); g = m["rnet"].eval(); pol = m["explore"].eval(); nav = m["navigate"].eval()
def bench(f, n=200):
    f(); ts=[]
    for _ in range(5):
        t0=time.perf_counter()
        for _ in range(n): f()
        ts.append((time.perf_counter()-t0)/n)
    return st.median(ts)
with torch.no_grad():
  for B in (1, 2, 3, 4, 5, 6, 8):
    x = torch.randint(0,255,(B,64,64,3),dtype=torch.uint8)
    tg = bench(lambda: g.embed(x))
    tc = bench(lambda: pol.cnn(x))
    print(f"B={B}: g {tg*1e3:.2f} ms, policy CNN {tc*1e3:.2f} ms")
