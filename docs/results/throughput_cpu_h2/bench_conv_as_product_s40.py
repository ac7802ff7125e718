"""Session 40: the policy CNN's layers 0 (9x9/5 on 64x64) and 1 (7x7/4 on 12x12) as im2col products against
conv2d, 600 views, one thread, forward and forward+backward; run beside a reproduction holding both cores."""
import torch, time, torch.nn.functional as F
torch.set_num_threads(1)
torch.manual_seed(0)
N=600
def conv_as_mm(x, w, b, s):
    k = w.shape[-1]
    p = x.unfold(2, k, s).unfold(3, k, s)  # N C oh ow k k
    n, c, oh, ow = p.shape[:4]
    cols = p.permute(0, 2, 3, 1, 4, 5).reshape(n * oh * ow, c * k * k)
    y = torch.addmm(b, cols, w.flatten(1).t())
    return y.view(n, oh, ow, -1).permute(0, 3, 1, 2)
def bench(f, reps=5):
    ts=[]
    for _ in range(reps):
        t=time.perf_counter(); f(); ts.append(time.perf_counter()-t)
    return min(ts)
for name, cin, cout, k, s, H, need_in in [("l0",3,32,9,5,64,False),("l1",32,64,7,4,12,True)]:
    x = torch.randn(N, cin, H, H, requires_grad=need_in)
    w = torch.randn(cout, cin, k, k, requires_grad=True); b = torch.randn(cout, requires_grad=True)
    ref = F.conv2d(x, w, b, s); alt = conv_as_mm(x, w, b, s)
    print(name, ref.shape, (ref-alt).abs().max().item())
    g = torch.randn_like(ref)
    def fc(): 
        y = F.conv2d(x, w, b, s); y.backward(g)
    def fm():
        y = conv_as_mm(x, w, b, s); y.backward(g)
    def fcf():
        with torch.no_grad(): F.conv2d(x, w, b, s)
    def fmf():
        with torch.no_grad(): conv_as_mm(x, w, b, s)
    for r in range(2):
        print(name, "fwd conv %.1f ms mm %.1f ms | fwd+bwd conv %.1f ms mm %.1f ms" % tuple(1e3*bench(f) for f in (fcf, fmf, fc, fm)))
