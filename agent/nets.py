"""The networks: ResNet-18 g, the reachability network R = f(g(x_i), g(x_j)), the policy CNN and the policies.

Images enter as uint8 [B, H, W, 3] and are scaled to [0, 1] here, so callers never normalise.
"""

from __future__ import annotations

import copy
import itertools
import math
import warnings

import torch
import torch.nn as nn
import torch.nn.functional as F


def to_chw(x: torch.Tensor) -> torch.Tensor:
    """uint8 [B, H, W, 3] -> float [B, 3, H, W] in [0, 1]."""
    return x.permute(0, 3, 1, 2).float().div_(255.0)


# --- ResNet-18 (He et al.), written here because torchvision does not import beside this torch ----------------------


class BasicBlock(nn.Module):
    def __init__(self, cin: int, cout: int, stride: int):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(cout)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(cout)
        self.down = None
        if stride != 1 or cin != cout:
            self.down = nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))

    def forward(self, x):
        out = F.relu(self.bn1(self.conv1(x)))
        out = self.bn2(self.conv2(out))
        return F.relu(out + (x if self.down is None else self.down(x)))


class ResNet18(nn.Module):
    """ResNet-18 without its classifier: [B, 3, H, W] -> [B, 512 * width]. width scales every stage."""

    def __init__(self, width: float = 1.0):
        super().__init__()
        chans = [max(8, int(round(c * width))) for c in (64, 128, 256, 512)]
        self.stem = nn.Sequential(nn.Conv2d(3, chans[0], 7, 2, 3, bias=False), nn.BatchNorm2d(chans[0]),
                                  nn.ReLU(inplace=True), nn.MaxPool2d(3, 2, 1))
        layers, cin = [], chans[0]
        for i, c in enumerate(chans):
            layers += [BasicBlock(cin, c, 1 if i == 0 else 2), BasicBlock(c, c, 1)]
            cin = c
        self.layers = nn.Sequential(*layers)
        self.out_dim = chans[-1]
        for m in self.modules():
            if isinstance(m, nn.Conv2d):
                nn.init.kaiming_normal_(m.weight, mode="fan_out", nonlinearity="relu")

    def forward(self, x):
        return torch.flatten(F.adaptive_avg_pool2d(self.layers(self.stem(x)), 1), 1)


class ReachabilityNet(nn.Module):
    """R(x_i, x_j) = f(g(x_i), g(x_j)) (paper section 3.1), f an MLP with two hidden layers.

    f's first layer acts on [g_i; g_j] and is split as W_a g_i + W_b g_j + b, so the memory side W_b m can be computed
    once, when m enters the SMB (`memory_key`), and novelty against J entries costs one [J, hidden] MLP pass.
    """

    def __init__(self, g_width: float = 1.0, hidden: int = 512):
        super().__init__()
        self.g = ResNet18(g_width)
        d = self.g.out_dim
        self.feat_dim = d
        self.f_a = nn.Linear(d, hidden)  # the current-observation half of f's first layer (holds the bias)
        self.f_b = nn.Linear(d, hidden, bias=False)  # the memory half
        self.f_rest = nn.Sequential(nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(), nn.Linear(hidden, 1))

    def embed(self, x_uint8: torch.Tensor) -> torch.Tensor:
        """g: uint8 [B, H, W, 3] -> [B, D]."""
        return self.g(to_chw(x_uint8))

    def query_key(self, g_x: torch.Tensor) -> torch.Tensor:
        return self.f_a(g_x)

    def memory_key(self, g_m: torch.Tensor) -> torch.Tensor:
        return self.f_b(g_m)

    def logits_from_keys(self, q: torch.Tensor, k: torch.Tensor) -> torch.Tensor:
        """q [..., H] (query side), k [..., H] (memory side), broadcast -> logits [...]."""
        return self.f_rest(q + k).squeeze(-1)

    def f(self, g_i: torch.Tensor, g_j: torch.Tensor) -> torch.Tensor:
        """Logit of R for feature pairs [B, D], [B, D] -> [B]."""
        return self.logits_from_keys(self.query_key(g_i), self.memory_key(g_j))

    def forward(self, x_i: torch.Tensor, x_j: torch.Tensor) -> torch.Tensor:
        """Logits of R for image pairs."""
        g = self.embed(torch.cat([x_i, x_j]))
        return self.f(g[: len(x_i)], g[len(x_i):])


class FrozenCopy:
    """A frozen TorchScript copy of one method of a module, for no-grad inference on the CPU: traced on a deep copy,
    batch norms folded into the convolutions, convolutions on oneDNN with their weights packed once
    (`torch.jit.optimize_for_inference`), so a call skips eager mode's per-call weight reorders and dispatch.

    `get(module, x)` returns the copy to call on x, rebuilt first if one of module's tensors changed in place since it
    was made (their version counters move with load_state_dict and optimiser steps; a tensor swapped for another, as
    `p.data = ...` does, is not seen), or None where it does not apply: disabled, module in training mode, grad
    enabled, x off the CPU or empty, or torch could not build it (then it warns once and stays off). The caller then
    runs the module eagerly. The copy agrees with eager mode to float rounding. It is not part of the module's state:
    a deep copy or a pickle of the holder starts without one."""

    def __init__(self, label: str, method: str = "forward", enabled: bool = True):
        self.label, self.method, self.enabled = label, method, enabled
        self._tensors: list[torch.Tensor] | None = None  # module's parameters and buffers when the copy was made
        self._versions: list[int] = []  # and their version counters then
        self._fast = None

    def get(self, module: nn.Module, x: torch.Tensor):
        if not self.enabled or module.training or x.device.type != "cpu" or torch.is_grad_enabled() or len(x) == 0:
            return None
        # the version counters of the tensors kept when the copy was made: about 20 us a call, where walking g's
        # modules for its tensors took about 0.5 ms (2 busy cores)
        if self._tensors is None or [t._version for t in self._tensors] != self._versions:
            self._tensors = list(itertools.chain(module.parameters(), module.buffers()))
            self._versions = [t._version for t in self._tensors]
            self._fast = self._build(module, x[:1])
        return self._fast

    def _build(self, module: nn.Module, example: torch.Tensor):
        try:
            with warnings.catch_warnings():  # TorchScript is deprecated in favour of torch.compile, which needs a
                warnings.simplefilter("ignore", DeprecationWarning)  # compiler at run time; pinned torch keeps it
                traced = torch.jit.trace(_Method(copy.deepcopy(module).eval(), self.method), example,
                                         check_trace=False)
                return torch.jit.optimize_for_inference(traced)
        except RuntimeError as e:
            warnings.warn(f"{self.label}: eager mode from now on, torch could not optimise it: {e}")
            self.enabled = False
            return None

    def __getstate__(self):
        return {"label": self.label, "method": self.method, "enabled": self.enabled}

    def __setstate__(self, state):
        self.__init__(**state)


class _Method(nn.Module):
    """One method of a module as a module's forward, for tracing."""

    def __init__(self, module: nn.Module, method: str):
        super().__init__()
        self.module, self.method = module, method

    def forward(self, x):
        return getattr(self.module, self.method)(x)


class InferenceG:
    """g for acting and evaluating (`AgentStep`, SPTM): on the CPU, rnet's g through a `FrozenCopy`. At the cpu
    preset's 64x64 views it ran 1.32x eager g at one view per call and 1.84x at an actor's 2 (`selfnav bench agent`
    reports the ratios; docs/results/throughput_cpu_h2/). Eager g wherever the copy does not apply (rnet in training
    mode, grad enabled, off the CPU, an empty batch, `enabled=False`)."""

    def __init__(self, rnet: ReachabilityNet, enabled: bool = True):
        self.rnet = rnet
        self.frozen = FrozenCopy("InferenceG", "embed", enabled)

    def __call__(self, x_uint8: torch.Tensor) -> torch.Tensor:
        """g: uint8 [B, H, W, 3] -> [B, D]."""
        fast = self.frozen.get(self.rnet, x_uint8)
        return self.rnet.embed(x_uint8) if fast is None else fast(x_uint8)


# --- policies -------------------------------------------------------------------------------------------------------


class PolicyCNN(nn.Module):
    """The policy CNN (a network other than g): 3 conv layers, kernels [9, 7, 5], strides [5, 4, 3], channels
    [32, 64, 128]. Layers whose input is smaller than the kernel are padded, so small presets' images fit.

    A padded layer with one output position (at 64x64 the last: a 5x5 kernel over a 2x2 map padded to 6x6) is
    computed as a matrix product of the real input with the part of the kernel that covers it: the same sums without
    the padding's zeros. As a convolution (oneDNN) its forward and backward took 31 ms per 300 views for the 4 of its
    25 taps that see the view, against 47 ms for the first layer; as the product, one cpu-preset PPO update alone ran
    1.3x faster (docs/results/throughput_cpu_h2/, session 39).

    With inference (runtime.inference_cnn), a no-grad call in eval mode on the CPU (acting, evaluating) runs a
    `FrozenCopy` of the layers, the same maths to float rounding; training and every call with grad run them eagerly."""

    def __init__(self, height: int, width: int, channels=(32, 64, 128), kernels=(9, 7, 5), strides=(5, 4, 3),
                 inference: bool = True):
        super().__init__()
        self.frozen = FrozenCopy("PolicyCNN", "eager", inference)
        layers, cin, h, w = [], 3, height, width
        self._single = {}  # index in self.net of a padded conv with one output position: (its input's h, w)
        for c, k, s in zip(channels, kernels, strides):
            pad = max(0, math.ceil((k - min(h, w)) / 2))
            oh, ow = (h + 2 * pad - k) // s + 1, (w + 2 * pad - k) // s + 1
            if pad and oh == ow == 1 and pad + max(h, w) <= k:  # the one window holds the whole real input
                self._single[len(layers)] = (h, w)
            layers += [nn.Conv2d(cin, c, k, s, pad), nn.ReLU()]
            h, w, cin = oh, ow, c
        self.net = nn.Sequential(*layers, nn.Flatten())
        self.out_dim = cin * h * w

    def forward(self, x_uint8):
        """uint8 [B, H, W, 3] -> [B, out_dim]."""
        fast = self.frozen.get(self, x_uint8)
        return self.eager(x_uint8) if fast is None else fast(x_uint8)

    def eager(self, x_uint8):
        x = to_chw(x_uint8)
        for i, layer in enumerate(self.net):
            if i in self._single:
                h, w = self._single[i]
                p = layer.padding[0]
                kernel = layer.weight[:, :, p:p + h, p:p + w]  # the taps that fall on the real input
                x = torch.addmm(layer.bias, x.flatten(1), kernel.flatten(1).t())[:, :, None, None]
            else:
                x = layer(x)
        return x


class MemoryTransformer(nn.Module):
    """One Transformer layer from the current features c_t onto the SMB (paper eq. 2):
    e_t = LN(Att(c_t, M_{t-1}) + c_t), h_t = LN(MLP(e_t) + e_t), with absolute temporal position embeddings of
    each entry's age (t - insertion step) added to its key. A learned null entry is always visible, so the first
    step (empty memory) is defined.

    With recent > 0 (policy.recent_views; not the paper) step t also attends to the agent's own views of steps
    t-recent..t-1: entries of g like the SMB's, through the same input layer and age embedding, told apart by a
    learned type vector added to them."""

    def __init__(self, mem_dim: int, d_model: int, heads: int, ffn: int, dropout: float, max_age: int,
                 recent: int = 0):
        super().__init__()
        self.heads, self.d, self.max_age, self.recent = heads, d_model, max_age, recent
        self.mem_in = nn.Linear(mem_dim, d_model)
        if recent:
            self.recent_type = nn.Parameter(torch.zeros(1, 1, d_model))
        self.age = nn.Embedding(max_age + 1, d_model)
        self.null = nn.Parameter(torch.zeros(1, 1, d_model))
        self.q, self.k, self.v = (nn.Linear(d_model, d_model) for _ in range(3))
        self.o = nn.Linear(d_model, d_model)
        self.ln1, self.ln2 = nn.LayerNorm(d_model), nn.LayerNorm(d_model)
        self.mlp = nn.Sequential(nn.Linear(d_model, ffn), nn.ReLU(), nn.Dropout(dropout), nn.Linear(ffn, d_model))
        self.drop = nn.Dropout(dropout)

    def forward(self, c: torch.Tensor, mem: torch.Tensor, mem_step: torch.Tensor, t: torch.Tensor,
                recent: torch.Tensor | None = None, recent_step: torch.Tensor | None = None) -> torch.Tensor:
        """c [E, T, d] queries at steps t [E, T]; mem [E, J, Dm] entries inserted at mem_step [E, J] (-1: padding).
        Step t sees the entries with 0 <= mem_step < t (M_{t-1}). With self.recent, recent [E, K, Dm] are g of
        the views of steps recent_step [E, K] (-1: padding), and step t sees those with 1 <= t - step <= recent
        (the learner passes a whole episode's views, an actor its last few). Returns h [E, T, d]."""
        E, T, _ = c.shape
        H, dh = self.heads, self.d // self.heads
        m = self.mem_in(mem)  # [E, J, d]
        age = (t[:, :, None] - mem_step[:, None, :]).clamp(0, self.max_age)  # [E, T, J]
        visible = (mem_step[:, None, :] >= 0) & (mem_step[:, None, :] < t[:, :, None])  # [E, T, J]
        if self.recent:
            if recent is None or recent_step is None:
                raise ValueError("this memory attention sees the recent views (policy.recent_views): pass recent "
                                 "and recent_step")
            back = t[:, :, None] - recent_step[:, None, :]  # [E, T, K]: how many steps ago each view was
            m = torch.cat([m, self.mem_in(recent) + self.recent_type], 1)
            age = torch.cat([age, back.clamp(0, self.max_age)], 2)
            visible = torch.cat([visible, (recent_step[:, None, :] >= 0) & (back >= 1) & (back <= self.recent)], 2)
        J = m.shape[1]
        q = self.q(c).view(E, T, H, dh).transpose(1, 2)  # [E, H, T, dh]
        k_m = self.k(m).view(E, J, H, dh).transpose(1, 2)  # [E, H, J, dh]
        k_age = self.k.weight @ self.age.weight.T  # [d, A]: key of each age embedding, added per (t, j)
        v = self.v(m).view(E, J, H, dh).transpose(1, 2)
        k_null = self.k(self.null).view(1, H, 1, dh)
        v_null = self.v(self.null).view(1, H, 1, dh)
        scores = torch.einsum("ehtd,ehjd->ehtj", q, k_m)
        # age term: q . (W_k age_emb) without materialising [E, T, J, d] keys
        qa = torch.einsum("ehtd,hda->ehta", q, k_age.view(H, dh, -1))  # [E, H, T, A]
        scores = scores + torch.gather(qa, 3, age[:, None].expand(E, H, T, J))
        scores = scores.masked_fill(~visible[:, None], float("-inf"))
        s_null = (q * k_null).sum(-1, keepdim=True)  # [E, H, T, 1]
        attn = torch.softmax(torch.cat([s_null, scores], -1) / math.sqrt(dh), -1)
        attn = self.drop(attn)
        out = attn[..., :1] * v_null + torch.einsum("ehtj,ehjd->ehtd", attn[..., 1:], v)
        out = self.o(out.transpose(1, 2).reshape(E, T, self.d))
        e = self.ln1(c + self.drop(out))
        return self.ln2(e + self.drop(self.mlp(e)))


class ReachAgreement(nn.Module):
    """R's own comparison of a view with the goal, for a navigation policy (policy.goal_reach): from a frozen copy
    of R's f, the last hidden layer of f(g(x_t), g(x*)) and R(x_t, x*) itself, [E*T, hidden + 1]. The copy is held
    in buffers (no gradient, no optimiser: the policy cannot move it) and taken from R when the navigation stage
    starts (`load_from`); until then it is zero and so is its output's hidden part."""

    def __init__(self, g_dim: int, hidden: int):
        super().__init__()
        self.out_dim = hidden + 1
        for name, shape in (("wa", (hidden, g_dim)), ("ba", (hidden,)), ("wb", (hidden, g_dim)),
                            ("w2", (hidden, hidden)), ("b2", (hidden,)), ("w3", (1, hidden)), ("b3", (1,))):
            self.register_buffer(name, torch.zeros(shape))

    @torch.no_grad()
    def load_from(self, rnet: ReachabilityNet) -> None:
        hidden, second, last = rnet.f_a, rnet.f_rest[1], rnet.f_rest[3]
        for buf, w in ((self.wa, hidden.weight), (self.ba, hidden.bias), (self.wb, rnet.f_b.weight),
                       (self.w2, second.weight), (self.b2, second.bias), (self.w3, last.weight), (self.b3, last.bias)):
            if buf.shape != w.shape:
                raise ValueError(f"R's f does not fit policy.goal_reach's copy: {tuple(w.shape)} against "
                                 f"{tuple(buf.shape)}")
            buf.copy_(w)

    def forward(self, g_x: torch.Tensor, g_goal: torch.Tensor) -> torch.Tensor:
        h = F.relu(F.linear(g_x, self.wa, self.ba) + F.linear(g_goal, self.wb))
        h = F.relu(F.linear(h, self.w2, self.b2))
        return torch.cat([h, torch.sigmoid(F.linear(h, self.w3, self.b3))], -1)


def policy_input(cnn: PolicyCNN, obs, goal=None, feat=None, goal_feat=None, goal_id=None,
                 compare: bool = False, reach: ReachAgreement | None = None, show_g: bool = True) -> torch.Tensor:
    """c_t of eqs. 2 and 7: CNN(x_t), or [CNN(x_t), CNN(x*)] with a goal; with g features, each CNN output is
    followed by its view's g: [CNN(x_t), g(x_t), CNN(x*), g(x*)]. With compare (policy.goal_compare) and a goal,
    [CNN(x_t) * CNN(x*), |CNN(x_t) - CNN(x*)|] follow: the two views' agreement, which a linear layer on the
    concatenation alone cannot form. With reach (policy.goal_reach) and a goal, R's own agreement of the two views
    follows last (ReachAgreement, from their g); show_g=False keeps the g features out of c_t otherwise, when only
    reach reads them. obs [E, T, H, W, 3] -> [E*T, C].

    goal is each step's goal view [E, T, H, W, 3], or, with goal_id [E, T], the episodes' distinct goal views
    [E, G, H, W, 3] (goal_feat [E, G, D]) of which step t has goal_id[t]: the CNN then runs once per goal, not once
    per step (the same c_t and gradients; a PPO batch holds a few goals per 300 steps)."""
    E, T = obs.shape[:2]
    c_obs = cnn(obs.flatten(0, 1))
    parts = [c_obs]
    if feat is not None and show_g:
        parts.append(feat.flatten(0, 1))
    if goal is not None:
        c_goal = cnn(goal.flatten(0, 1))
        if goal_id is not None:
            rows = torch.arange(E, device=goal_id.device)[:, None]
            c_goal = c_goal.view(E, goal.shape[1], -1)[rows, goal_id].flatten(0, 1)  # [E, G, C] -> [E*T, C]
            if goal_feat is not None:
                goal_feat = goal_feat[rows, goal_id]
        parts.append(c_goal)
        if goal_feat is not None and show_g:
            parts.append(goal_feat.flatten(0, 1))
        if compare:
            parts += [c_obs * c_goal, (c_obs - c_goal).abs()]
        if reach is not None:
            if feat is None or goal_feat is None:
                raise ValueError("policy.goal_reach needs g(x_t) and g(x*) (feat, goal_feat)")
            parts.append(reach(feat.flatten(0, 1), goal_feat.flatten(0, 1)))
    return torch.cat(parts, -1) if len(parts) > 1 else parts[0]


def input_dim(cnn: PolicyCNN, g_dim: int, goal: bool, compare: bool, reach_dim: int = 0) -> int:
    """The width of policy_input's c_t."""
    return ((cnn.out_dim + g_dim) * (2 if goal else 1) + (2 * cnn.out_dim if goal and compare else 0)
            + (reach_dim if goal else 0))


def takes_g(policy: nn.Module) -> bool:
    """Whether a policy takes g(x_t) and g(x*) beside its views: it sees them (policy.see_g) or reads R's agreement
    of them (policy.goal_reach)."""
    return bool(getattr(policy, "g_dim", 0) or getattr(policy, "reach", None) is not None)


class SMBPolicy(nn.Module):
    """Exploration (goal=False) or navigation (goal=True) policy: CNN features of x_t (and of the goal x*),
    a Transformer layer over the SMB, then linear policy logits and value (paper eqs. 2 and 5). With
    recent_views, the attention also sees g of the policy's own last recent_views views (MemoryTransformer)."""

    def __init__(self, cnn: PolicyCNN, mem_dim: int, d_model: int, heads: int, ffn: int, dropout: float,
                 max_age: int, goal: bool, n_actions: int = 3, g_dim: int = 0, recent_views: int = 0,
                 goal_compare: bool = False, distance_head: bool = False, reach: ReachAgreement | None = None):
        super().__init__()
        self.cnn, self.goal, self.g_dim, self.recent_views = cnn, goal, g_dim, recent_views
        self.goal_compare = goal_compare and goal
        self.reach = reach if goal else None
        """R's agreement of x_t with the goal (policy.goal_reach); None without it."""
        self.c_in = nn.Linear(input_dim(cnn, g_dim, goal, self.goal_compare, _out_dim(self.reach)), d_model)
        self.att = MemoryTransformer(mem_dim, d_model, heads, ffn, dropout, max_age, recent_views)
        self.pi = nn.Linear(d_model, n_actions)
        self.v = nn.Linear(d_model, 1)
        self.dist = nn.Linear(d_model, 1) if distance_head else None
        """The auxiliary distance-to-goal head (ppo.distance_coef), beside the value head; None without it."""

    def forward(self, obs, t, mem, mem_step, goal=None, feat=None, goal_feat=None, goal_id=None, recent=None,
                recent_step=None, *, with_distance: bool = False):
        """obs uint8 [E, T, H, W, 3]; t [E, T]; mem [E, J, Dm]; mem_step [E, J]; goal uint8 [E, T, H, W, 3];
        with g_dim or reach, feat [E, T, D] = g(x_t) and goal_feat [E, T, D] = g(x*). With goal_id [E, T], goal and
        goal_feat hold each episode's G goals instead ([E, G, ...]; see policy_input). With recent_views, recent
        [E, K, Dm] and recent_step [E, K] are the recent views' g and steps (MemoryTransformer.forward). Returns
        logits [E, T, A] and value [E, T]; with_distance, also the distance head's prediction [E, T]."""
        E, T = obs.shape[:2]
        c = _input(self, obs, goal, feat, goal_feat, goal_id)
        c = self.c_in(c).view(E, T, -1)
        h = self.att(c, mem, mem_step, t, recent, recent_step)
        return _heads(self, h, with_distance)


class FeedForwardPolicy(nn.Module):
    """No memory: policy and value on c_t alone (the EC baseline and the no-memory ablation), or on
    [CNN(x_t), CNN(x*)] (goal=True: the supervised navigation baseline)."""

    def __init__(self, cnn: PolicyCNN, d_model: int, goal: bool, n_actions: int = 3, g_dim: int = 0,
                 goal_compare: bool = False, distance_head: bool = False, reach: ReachAgreement | None = None):
        super().__init__()
        self.cnn, self.goal, self.g_dim = cnn, goal, g_dim
        self.goal_compare = goal_compare and goal
        self.reach = reach if goal else None
        self.body = nn.Sequential(nn.Linear(input_dim(cnn, g_dim, goal, self.goal_compare, _out_dim(self.reach)),
                                            d_model), nn.ReLU())
        self.pi = nn.Linear(d_model, n_actions)
        self.v = nn.Linear(d_model, 1)
        self.dist = nn.Linear(d_model, 1) if distance_head else None

    def forward(self, obs, t=None, mem=None, mem_step=None, goal=None, feat=None, goal_feat=None, goal_id=None,
                recent=None, recent_step=None, *, with_distance: bool = False):
        E, T = obs.shape[:2]
        c = _input(self, obs, goal, feat, goal_feat, goal_id)
        h = self.body(c).view(E, T, -1)
        return _heads(self, h, with_distance)


def _out_dim(reach: ReachAgreement | None) -> int:
    return 0 if reach is None else reach.out_dim


def _input(policy: nn.Module, obs, goal, feat, goal_feat, goal_id) -> torch.Tensor:
    """policy_input for one of the two policies: the goal only for a navigator, g only for one that takes it."""
    g = takes_g(policy)
    return policy_input(policy.cnn, obs, goal if policy.goal else None, feat if g else None,
                        goal_feat if g else None, goal_id, policy.goal_compare, policy.reach, bool(policy.g_dim))


def _heads(policy: nn.Module, h: torch.Tensor, with_distance: bool):
    """(logits, value) of a policy's last features h [E, T, d]; with_distance, its distance head's output too."""
    out = (policy.pi(h), policy.v(h).squeeze(-1))
    if not with_distance:
        return out
    if policy.dist is None:
        raise ValueError("this policy has no distance head: it is made with one when ppo.distance_coef > 0")
    return (*out, policy.dist(h).squeeze(-1))


def _copy_input_layer(nav: nn.Linear, explore: nn.Linear) -> None:
    """nav's input is [CNN(x_t), ...goal and g columns]; explore's is CNN(x_t): its weights go to the first
    columns, the others are zeroed, so nav's output equals explore's whatever the rest of its input."""
    n = explore.in_features
    nav.weight.zero_()
    nav.weight[:, :n] = explore.weight
    nav.bias.copy_(explore.bias)


@torch.no_grad()
def warm_start_navigation(nav: nn.Module, explore: nn.Module, whole: bool) -> list[str]:
    """Start the navigation policy from the exploration policy: the CNN always (the two stages share it); with
    whole=True and the same kind of policy (SMB after SMB, feed-forward after feed-forward) also its input layer
    (goal columns zero), attention and action head, so its logits equal the explorer's until it learns to use the
    goal. The value head stays fresh: the explorer's predicts another reward. Returns the parts copied."""
    nav.cnn.load_state_dict(explore.cnn.state_dict())
    parts = ["cnn"]
    if not whole or type(nav) is not type(explore):
        return parts
    if isinstance(nav, SMBPolicy):
        _copy_input_layer(nav.c_in, explore.c_in)
        missing, unexpected = nav.att.load_state_dict(explore.att.state_dict(), strict=False)
        if unexpected or set(missing) - {"recent_type"}:  # only the recent views' type vector is nav's own
            raise ValueError(f"cannot warm-start the navigation attention: missing {missing}, unexpected {unexpected}")
        parts += ["c_in", "att"]
    else:
        _copy_input_layer(nav.body[0], explore.body[0])
        parts += ["body"]
    nav.pi.load_state_dict(explore.pi.state_dict())
    return parts + ["pi"]


def needs_view_features(policy: nn.Module) -> bool:
    """Whether a policy takes g of its views beside the views (policy.see_g, policy.goal_reach or
    policy.recent_views): the actor then sends g(x_t) with each step, and the learner's batch holds it."""
    return takes_g(policy) or bool(getattr(policy, "recent_views", 0))


def make_policy(kind: str, cfg, mem_dim: int) -> nn.Module:
    """kind: 'explore' | 'navigate' (SMB attention), 'explore_nomem' | 'navigate_ff' (feed-forward)."""
    pc, ec = cfg.policy, cfg.env
    cnn = PolicyCNN(ec.height, ec.width, pc.cnn_channels, pc.cnn_kernels, pc.cnn_strides, cfg.runtime.inference_cnn)
    g_dim = mem_dim if pc.see_g and kind.startswith("navigate") else 0  # the SMB holds g features: g's size
    distance = cfg.ppo.distance_coef > 0 and kind.startswith("navigate")
    reach = ReachAgreement(mem_dim, cfg.rnet.f_hidden) if pc.goal_reach and kind.startswith("navigate") else None
    if kind in ("explore", "navigate"):
        return SMBPolicy(cnn, mem_dim, pc.d_model, pc.heads, pc.ffn, pc.dropout, pc.max_age, goal=kind == "navigate",
                         g_dim=g_dim, recent_views=pc.recent_views if kind == "navigate" else 0,
                         goal_compare=pc.goal_compare, distance_head=distance, reach=reach)
    if kind in ("explore_nomem", "navigate_ff"):
        return FeedForwardPolicy(cnn, pc.d_model, goal=kind == "navigate_ff", g_dim=g_dim,
                                 goal_compare=pc.goal_compare, distance_head=distance, reach=reach)
    raise ValueError(f"unknown policy kind {kind!r}")
