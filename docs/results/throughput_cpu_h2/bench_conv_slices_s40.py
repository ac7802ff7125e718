"""Session 40: the policy CNN's layer 1 (7x7/4 on 12x12, 4 output windows) as 4 slices and one product against
conv2d, 600 views, one thread, forward+backward; run beside a reproduction holding both cores."""
import torch, time, torch.nn.functional as F
torch.set_num_threads(1)
torch.manual_seed(0)
N=600
def conv_slices(x, w, b, s):
    k = w.shape[-1]; H = x.shape[2]; o = (H - k)//s + 1
    wins = [x[:, :, i*s:i*s+k, j*s:j*s+k] for i in range(o) for j in range(o)]
    cols = torch.stack(wins, 1).flatten(2)  # N, o*o, C*k*k
    y = torch.matmul(cols, w.flatten(1).t()) + b
    return y.transpose(1, 2).reshape(x.shape[0], -1, o, o)
def bench(f, reps=5):
    ts=[]
    for _ in range(reps):
        t=time.perf_counter(); f(); ts.append(time.perf_counter()-t)
    return min(ts)
x = torch.randn(N, 32, 12, 12, requires_grad=True)
w = torch.randn(64, 32, 7, 7, requires_grad=True); b = torch.randn(64, requires_grad=True)
ref = F.conv2d(x, w, b, 4); alt = conv_slices(x, w, b, 4)
print((ref-alt).abs().max().item())
g = torch.randn_like(ref)
ref.backward(g); gx, gw = x.grad.clone(), w.grad.clone(); x.grad=None; w.grad=None; b.grad=None
alt.backward(g); print((gx-x.grad).abs().max().item(), (gw-w.grad).abs().max().item()/gw.abs().max().item())
def fc(): F.conv2d(x, w, b, 4).backward(g)
def fs(): conv_slices(x, w, b, 4).backward(g)
def fcw():
    xd = x.detach(); F.conv2d(xd, w, b, 4).backward(g)
for r in range(3):
    print("fwd+bwd conv %.1f ms slices %.1f ms conv(no dx) %.1f" % tuple(1e3*bench(f) for f in (fc, fs, fcw)))
