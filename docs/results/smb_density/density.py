"""Does a denser SMB make the memory graph a better map? The base run's explorer, from the entrance, with the SMB's
insertion threshold memory.tau raised at evaluation only (the explorer trained at the preset's 0.5): entries, how the
graph's edge counts rank true geodesic distances between entries (Spearman), and how far the localisation p_t lies
from the agent. Usage: python density.py RUN [EPISODES] [STEPS ...]  (taus 0.5 0.6 0.7 0.8; each setting is
`selfnav graph RUN --episodes EPISODES --steps STEPS --tau TAU`)."""
import json
import sys

import torch

from selfnav.evaluation.graph_fidelity import graph_report

torch.set_num_threads(1)
run = sys.argv[1]
episodes = int(sys.argv[2]) if len(sys.argv) > 2 else 3
rows = []
for steps in [int(s) for s in sys.argv[3:]] or [300, 1000]:
    for tau in (0.5, 0.6, 0.7, 0.8):
        rows.append({"steps": steps, "tau": tau, **graph_report(run, episodes, steps=steps, tau=tau)["mean"]})
        print(json.dumps(rows[-1]), flush=True)
print("| steps | tau | entries | edges | connected | Spearman(edges, m) | edge m (median) | p_t from agent m (median) | "
      "p_t > 3 m |")
print("|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r['steps']} | {r['tau']} | {r['entries']:.1f} | {r['edges']:.1f} | {r['connected']:.0%} | "
          f"{r['spearman']:.2f} | {r['edge_m_median']:.2f} | {r['localisation_m_median']:.2f} | "
          f"{r['localisation_far']:.0%} |")
