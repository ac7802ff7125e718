"""One typed config for the whole system, with three presets.

- `paper`: every value of the paper's section 4 (160x120 images, ResNet-18 g, 20 random walks of 20k steps, PPO
  batches of 16 episodes of 1000 steps ...).
- `cpu`: scaled so that the three stages of one small house train in about an hour on 2 CPU cores: 64x64 images,
  a quarter-width ResNet-18 trained with in-batch pairs (same labels, many pairs per g pass), shorter walks and
  episodes. The structure is the paper's.
- `tiny`: seconds, for tests.

`validate()` reports every problem at once; `to_dict` / `from_dict` round-trip through JSON for run folders.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field

from selfnav.agent.rewards import DENSE_RULES


@dataclass
class EnvConfig:
    width: int = 160
    """Observation width in pixels (the paper: 160)."""
    height: int = 120
    """Observation height in pixels (the paper: 120)."""
    forward_step: float = 1.0
    """Metres moved by the forward action (the paper: 1 m)."""
    turn_deg: float = 45.0
    """Degrees turned by each turn action (the paper: 45)."""
    hfov_deg: float = 90.0
    """Horizontal field of view of the camera in degrees (the paper does not state one; 90 is Habitat's default, the
    cpu preset's 120). Eval sets record theirs, and a run refuses one rendered at another."""
    n_rooms: int | None = None
    """Rooms per floor of generated houses (None: drawn from 5..8)."""
    n_floors: int = 1
    """Floors of generated houses (1 or 2)."""
    renderer: str = "tiny"
    """PyBullet's renderer: "tiny" (TinyRenderer, CPU; the default everywhere) or "egl" (the EGL plugin, for GPU
    hosts; slower under software GL). The two shade views differently: keep one renderer for a whole run."""


@dataclass
class RNetConfig:
    g_width: float = 1.0
    """Width multiplier of the ResNet-18 g (1.0: 512-d features, as the paper)."""
    f_hidden: int = 512
    """Width of f's two hidden layers (the paper: 512)."""
    k: int = 5
    """Maximal action distance of a positive pair (the paper: 5)."""
    gamma: int = 5
    """Negatives are at least gamma * k steps apart (Episodic Curiosity: 5)."""
    n_walks: int = 20
    """Random-walk trajectories per house (the paper: 20)."""
    walk_len: int = 20_000
    """Steps per random walk (the paper: 20k)."""
    pairs_per_walk: int = 40_000
    """Pairs drawn from each walk (the paper: 40k, so 800k pairs)."""
    epochs: int = 20
    batch: int = 128
    """Pairs per SGD step with the "pairs" sampler; frames per step with "groups"."""
    sampler: str = "pairs"
    """"pairs": the paper's, pairs_per_walk balanced pairs per walk, each pair embedded on its own. "groups": each
    step embeds `batch` frames (groups of group_size within k steps of an anchor) once and scores every labelled
    pair among them (same labels, many more pairs per g pass: the CPU presets)."""
    group_size: int = 4
    """Frames per group with the "groups" sampler (at most 2k + 1)."""
    walks_per_batch: int = 4
    """Walks the groups of one "groups" step come from (pairs across walks have no label)."""
    augment_shift: int = 0
    """Training-time augmentation with the "groups" sampler: random translations of up to this many pixels and a
    random brightness scale in [0.8, 1.2] (0: none, as the paper). Measured at 4 on house 3 under the cpu preset:
    fresh-walk accuracy 0.821 against 0.872 without (docs/results/rnet_dev_h2/, session 17)."""
    lr: float = 0.1
    lr_schedule: str = "constant"
    """"constant": lr throughout, as the paper. "cosine": lr decays along half a cosine from lr to 0 over the
    epochs' SGD steps (a deviation, the cpu preset's since session 29: +0.5 points of fresh-walk accuracy on houses 3
    and 11 at 9 epochs, the same walks; docs/results/rnet_dev_h2/)."""
    momentum: float = 0.9
    weight_decay: float = 1e-7


@dataclass
class MemoryConfig:
    tau: float = 0.5
    """Novelty threshold: x_t enters the SMB when max_m R(x_t, m) < tau; also the sparse navigation threshold."""
    capacity: int = 1000
    """Most entries an SMB holds. When full, nothing more is inserted and no curiosity reward is paid (the reward
    is for entering the memory). The paper's episodes are 1000 steps, so the paper preset never reaches it."""
    alpha: float = 1.0
    """Curiosity reward per insertion."""
    beta_ec: float = 0.5
    """Episodic Curiosity's beta in alpha * (beta - s) (the continuous baseline)."""
    beta_nav: float = 1.0
    """Sparse navigation reward when R(x_t, x*) > tau."""
    tau_reach: float | None = None
    """The agent counts its goal as reached, and earns the sparse reward, when R(x_t, x*) > tau_reach; None: tau,
    as the paper's reward (eq. 6) states. `selfnav rnet eval` shows how far from the goal each threshold fires."""
    reach_steps: int = 1
    """The goal counts as reached only when R(x_t, x*) > tau_reach on this many steps running, this one included;
    1: eq. 6 as the paper. Offline on a full R (docs/results/reach_rules/, session 49), at 2 the first firing came
    within 1 m of the goal for 24% of goals against 12% at 1, and caught 62% of the true arrivals against 72%; trained
    at 2 on house 2 (docs/results/goal_reach_full/, sessions 51-52), +3.0 ± 1.5 SPL over six seeds a side; on
    untouched house 14 (sessions 52-53), -1.5 ± 0.9 over five pairs: not carried over, 1 in every preset."""
    reach_graph_edges: int | None = None
    """With a number k, the agent (ours, goals from its memory) also counts its goal reached only if, a step
    earlier, its memory-graph distance to the goal was at most k edges; None: R alone, as the paper."""
    beta_dense: float = 1.0
    """Scale of the dense navigation reward (eq. 7 pays one per memory-graph edge of progress; the paper states no
    scale: 1.0). A knob for this scale's coarse graphs, where a goal pays several edges against beta_nav's one."""
    dense_rule: str = "minima"
    """How the dense reward reads the graph distance l_t to the goal (`agent.rewards.dense_nav_rewards`): minima,
    eq. 7 as the paper (new minima pay; walking away and back costs nothing but time); progress, l_{t-1} - l_t
    signed, so a detour earns nothing net (a deviation, for the path efficiency Ours lacks at the cpu scale:
    its successes walk 3.5-6.5x the shortest path, docs/results/smb_goals/). Measured at progress under Ours-dense
    on house 2, three seeds a side: 13.5 ± 2.7 SPL against the preset's 16.5 ± 0.5, paths as long (2.8-3.9x the
    shortest against 3.1-3.5x); minima in every preset (docs/results/nav_dev_h2/, session 23)."""


@dataclass
class PolicyConfig:
    cnn_channels: tuple[int, int, int] = (32, 64, 128)
    cnn_kernels: tuple[int, int, int] = (9, 7, 5)
    cnn_strides: tuple[int, int, int] = (5, 4, 3)
    d_model: int = 64
    """Attention hidden dimension (the paper: 64)."""
    heads: int = 2
    ffn: int = 128
    """Feed-forward hidden dimension (the paper: 128)."""
    dropout: float = 0.1
    max_age: int = 1000
    """Temporal position embeddings cover ages 0..max_age steps (older entries share the last one)."""
    see_g: bool = False
    """The navigation policy also sees g(x_t) and g(x*), the frozen stage-1 features, beside its CNN's (R is
    f(g(x_t), g(x*))). The paper's policies see g only through the SMB (False); a deviation for presets that choose
    it. The exploration policy is unchanged, so an exploration stage trained either way can be reused."""
    goal_compare: bool = False
    """The navigation policies (SMB and feed-forward) also see CNN(x_t) * CNN(x*) and |CNN(x_t) - CNN(x*)| beside
    the two features (a siamese comparison: how far the view agrees with the goal, which the paper's linear layer on
    [CNN(x_t), CNN(x*)] must otherwise learn to form). False is the paper; a deviation for presets that choose it.
    The exploration policy has no goal and is unchanged. Measured under Ours-dense on house 2, three seeds: 13.1 ±
    2.1 SPL against the preset's 12.9 ± 1.5 (docs/results/nav_dev_h2/, session 29)."""
    goal_reach: bool = False
    """The navigation policies (SMB and feed-forward) also see R's own agreement of x_t with the goal: the last
    hidden layer of f(g(x_t), g(x*)) and R(x_t, x*), from a copy of R's f frozen into the policy when the navigation
    stage starts (nets.ReachAgreement). Self-supervised (R is the method's own); it hands the policy a comparison
    of the two views that stage 1 has already learnt, which its CNN otherwise has to learn from the reward. False
    is the paper; a deviation for presets that choose it. Measured on house 2 on a quick R (3 epochs): shown
    another goal's view it scored as well, from the entrance (supervised, -0.8 ± 1.9 SPL per goal) and under
    Ours-dense (-0.6 ± 3.9), and below the control in both (19.8 against 32.2; under Ours-dense 13.0 against 17.7
    over two seeds, -4.7 ± 2.7) (docs/results/nav_dev_h2/, session 44). Trained on 10 goals, where the control
    shows a little goal use, it gained +2.2 ± 1.8 from its own views against the control's +2.5 ± 1.7 (session 45)."""
    recent_views: int = 0
    """The navigation policy's attention also sees g of its own last recent_views views (steps t-k..t-1 that it
    acted at), beside the SMB: a short-term memory of where it has just been, which the SMB (novel views only) does
    not give once the house is explored. 0 is the paper (the SMB alone); a deviation for presets that choose it.
    The SMB policy only (a feed-forward navigator has no attention); the exploration policy is unchanged.
    Measured at 16 under Ours-dense on house 2, three seeds: 11.8 SPL against the preset's 14.9, within the errors
    (docs/results/nav_dev_h2/, session 17)."""
    waypoint_ahead: int = 0
    """With k > 0, the navigation policy is shown, in place of the goal's view, the view of the SMB entry k
    memory-graph edges along the shortest path from its localisation p_t to the goal's entry (the goal's own view
    when it is nearer, or when the graph has no path), as SPTM's waypoints: a goal a few metres ahead instead of one
    anywhere in the house. In training the goal's entry is the one it was drawn from (ours) or the one R localises it
    at (goals from the eval set); at evaluation, the one R localises the goal view at. The rewards still measure the
    goal itself. 0 is the paper (the goal's view); a deviation for presets that choose it. Measured at 1 under
    Ours-dense on house 2, three seeds: 12.9 ± 0.6 SPL against the preset's 12.9 ± 1.5; at evaluation R localised
    the goal view more than 5 m from the goal for 40-50% of the goals (docs/results/nav_dev_h2/, session 30)."""


@dataclass
class PPOConfig:
    episodes_per_batch: int = 16
    episode_len: int = 1000
    epochs: int = 4
    minibatches: int = 4
    """Minibatches per epoch; each is a set of whole episodes."""
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip: float = 0.1
    entropy_coef: float = 0.01
    value_coef: float = 0.5
    max_grad_norm: float = 0.5
    lr: float = 1e-4
    weight_decay: float = 1e-7
    rms_alpha: float = 0.98
    rms_eps: float = 1e-5
    warmup_steps: int = 300
    """Optimiser steps of linear learning-rate warm-up."""
    max_policy_lag: int = 2
    """Steps collected by a policy more than this many versions old are masked out of the loss."""
    navigate_lr: float | None = None
    """The navigation stage's learning rate (None: lr, the paper's one value for both stages). A deviation for
    presets whose navigation budget is far below the paper's; the cpu preset's value says what measured it."""
    navigate_clip: float | None = None
    """The navigation stage's PPO clipping (None: clip, as the paper)."""
    navigate_epochs: int | None = None
    """The navigation stage's passes over each batch (None: epochs, as the paper): more optimiser steps per collected
    step, for presets whose navigation stage collects far fewer steps than the paper's. Measured at 8 on house 2 over
    three seeds (docs/results/nav_dev_h2/): -0.8 ± 2.3 SPL against the shared 4; not in any preset."""
    navigate_gamma: float | None = None
    """The navigation stage's discount (None: gamma, the paper's one value for both stages). A lower one makes an
    early arrival worth more than a late one (at 0.99 a reward 30 steps later still counts 0.74); not in the paper.
    Measured at 0.95 on house 2 over three seeds (docs/results/nav_dev_h2/): +1.0 ± 1.5 SPL, successes walk 2.3-3.1x
    the shortest path against 3.3-4.2x; at 0.9 +0.5 ± 2.0, successes 1.6-4.3x. At 0.95 on fresh house 11 (one seed,
    docs/results/repro_g95/) Ours-dense scored 0.74x Random, successes 5.5x the shortest path: not in any preset."""
    hindsight_coef: float = 0.0
    """Weight of a self-supervised hindsight loss on the navigation policy (not in the paper; 0: off): for a step
    x_t of its own trajectory, a view x_u it went on to see within hindsight_horizon steps of the same goal becomes
    the goal, and the policy is trained by cross-entropy to take the action it took, pi(a_t | x_t, x*=x_u) (goal-
    conditioned supervised learning, Ghosh et al. 2021), a dense signal for the goal's input weights
    (`learner.ppo.hindsight_goals`). Measured at weight 1, horizon 30, on house 2 at the cpu budget, it taught no
    use of the goal and cost SPL (docs/results/nav_dev_h2/, session 15); at horizon 5 under the paper's protocol,
    three seeds, +1.6 ± 1.8 SPL with its cross-entropy again tracking the entropy (session 27): off in every preset."""
    hindsight_horizon: int = 30
    """The latest future step a hindsight goal is drawn from (uniform over 1..horizon steps ahead, within the
    current goal's segment: not across an arrival, a goal switch or a respawn)."""
    explorer_kl_coef: float = 0.0
    """Weight of a penalty KL(pi_nav || pi_explore) on the navigation policy, each step's action distribution held
    near the trained explorer's on the same view and memory (not in the paper; 0: off). The explorer ignoring its goal
    scores as much SPL as the trained navigators at the cpu budget (docs/results/repro_cpu2_h78/, house 8); started
    as the explorer, a navigator went from 15.0 to 13.7 SPL in training on house 2 (within the errors). The penalty
    is meant to keep what the explorer does well while PPO learns the goal (`learner.ppo.reference_kl`). Measured at
    0.1 with `stages.nav_init=explore` on house 2 over three seeds (docs/results/nav_dev_h2/, session 27): -0.6 ±
    1.5 SPL against the preset, below the explorer's own goal-blind score; not in any preset."""
    distance_coef: float = 0.0
    """Weight of an auxiliary loss on the navigation policy (not in the paper; 0: off): a head on the policy's last
    features predicts each step's distance to its goal, log(1 + min(d, 20)) by a Huber loss (`learner.ppo.
    distance_loss`), a dense signal every step for the weights that compare the view, the goal and the memory, as
    auxiliary depth and loop-closure losses were for Mirowski et al. (2017). d is what each method's reward already
    measures: for ours, the memory-graph distance from the localisation p_t to the goal's entry (edges; self-
    supervised, as eq. 7's l_t), steps where the graph has no path left out; for goals of the eval set (the supervised
    baseline), the true geodesic distance (metres). The actors send it as goal_dist. Measured at 1 under Ours-dense
    on house 2, three seeds (docs/results/nav_dev_h2/, session 31): 12.6 ± 0.3 SPL (-0.3 ± 1.5) against the
    preset's 12.9 ± 1.5, more true arrivals in training; at evaluation the head explained no more of the graph
    distance's spread than its mean does. Off in every preset."""
    adv_norm: str = "batch"
    """batch: advantages z-scored within each batch (PPO's usual way; the paper does not say). running: centred per
    batch, divided by the spread of all the stage's advantages so far, so that a batch with no reward in it makes a
    small step (`learner.ppo.scale_advantages`)."""

    def for_stage(self, stage: str) -> "PPOConfig":
        """These settings as `stage`'s PPO uses them: the navigation stage takes navigate_lr, navigate_clip,
        navigate_epochs and navigate_gamma where they are set."""
        if stage != "navigate":
            return self
        own = {name: getattr(self, f"navigate_{name}") for name in ("lr", "clip", "epochs", "gamma")}
        return dataclasses.replace(self, **{name: v for name, v in own.items() if v is not None})


NAV_REWARDS = ("sparse_nav", "dense_nav", "oracle_goal", "oracle_progress")
"""The reward sources (`protocol.schema.REWARD_SOURCES`) a navigation stage may sum."""


@dataclass
class StageConfig:
    explore_updates: int = 300
    """PPO updates of the exploration stage."""
    navigate_updates: int = 300
    """PPO updates of the navigation stage."""
    nav_explore_steps: int = 1000
    """Exploration steps that build the SMB and graph before each navigation phase (the paper: 1000)."""
    nav_steps: int = 1000
    """Steps of each navigation phase (the paper: 1000)."""
    explore_policy: str = "smb"
    """smb: attention over the SMB (ours); nomem: policy on c_t only (EC baseline, no-memory ablation)."""
    explore_reward: str = "curiosity"
    """curiosity (ours, discrete), ec (continuous, Episodic Curiosity) or oracle_coverage (supervised topline)."""
    navigate_policy: str = "smb"
    """smb (ours) or ff (feed-forward goal-conditioned: the supervised baseline)."""
    navigate_rewards: tuple[str, ...] = ("sparse_nav", "dense_nav")
    """Reward sources summed in the navigation stage: Ours-dense (sparse_nav, dense_nav), Ours-sparse
    (sparse_nav,) or the supervised baseline (oracle_goal,). oracle_progress adds a dense oracle reward to the
    supervised baseline (new minima of the true geodesic distance, `agent.rewards.OracleProgress`; not in the paper)."""
    oracle_progress_per_metre: float = 1.0
    """The oracle_progress reward per metre of new closest approach to the goal (the arrival pays 10)."""
    nav_goals: str = "memory"
    """Where training goals come from: memory (ours: a random SMB entry), walked (a random view of the episode's
    own walk so far, any step, not only those that entered the SMB: still self-supervised, its dense reward heads
    for the entry R localises the view at; it keeps every view of the episode, 115 MB per env at the paper's
    2000 steps of 160x120; not in the paper) or evalset (the supervised baseline, trained on the
    evaluation goals as the paper does; a goal then counts as reached by the true distance)."""
    nav_init: str = "cnn"
    """How the navigation policy starts: cnn (with the exploration policy's CNN, the rest fresh) or explore (as the
    exploration policy: CNN, input layer, attention and action head copied, the goal's input weights zero, so before
    its first update it acts as the explorer does, whatever the goal; the value head starts fresh). With a
    feed-forward navigation policy after an SMB explorer (the supervised baseline) the two share only the CNN. The
    paper does not say how its navigation policy starts; explore is a deviation for presets that choose it.
    checkpoint: as the navigation policy of the `--init-from` checkpoint (one pretrained outside the learner, e.g.
    docs/results/nav_dev_h2/gcbc.py's goal-conditioned cloning of the explorer's walks); only with --init-from."""
    goal_curriculum: int = 0
    """Navigation updates over which training goals grow from near to any: a goal within 2 + 8 u / n memory-graph
    edges of the agent's localisation at update u (ours; the supervised baseline: within 2 + 18 u / n metres, true
    distance), then any goal. 0: none (the paper draws any goal from the start)."""
    train_goals: tuple[int, ...] = ()
    """The supervised baseline (nav_goals = evalset) trains on these goals of the house's eval set only (indices);
    empty: all of them. With one goal and nav_respawn it is the simplest navigation task there is, a diagnostic of
    what PPO learns at a budget, not the paper's method."""
    nav_respawn: bool = False
    """After a goal counts as reached, the agent goes back to the house's entrance and the next goal is set, so a
    navigation phase is a row of trials from the entrance (episodic ImageGoal navigation) instead of one walk from
    goal to goal (the paper). For diagnostics; its SMB and graph are kept."""
    eval_goals: int = 100
    """Goals in a house's eval set (the paper: 100)."""
    coverage_episodes: int = 10
    """Exploration episodes from the entrance whose mean coverage an evaluation reports."""
    curve_every: int = 0
    """Navigation updates between the learner's policy snapshots (checkpoints/curve_<update>.pt, also one before the
    first update), which `reproduce` evaluates on `curve_goals` goals for its learning curves; 0: none."""
    curve_goals: int = 10
    """Goals of the learning curves' small fixed evaluation (the first ones of the house's eval set)."""


@dataclass
class RuntimeConfig:
    envs_per_actor: int = 2
    """Envs simulated by one actor process; their inference is batched."""
    chunk_len: int = 100
    """Steps per trajectory chunk on the wire."""
    inference_g: bool = True
    """Actors and evaluations run g through `nets.InferenceG` (a frozen, optimised copy on the CPU: 1.8x eager g at an
    actor's 2 views, 1.09x the exploration stage end to end; docs/results/throughput_cpu_h2/); false: eager g. The two
    agree to float rounding, so a view near tau can enter the SMB under one and not the other."""
    inference_cnn: bool = True
    """The policies' CNN (and SPTM's) runs through a frozen, optimised copy (`nets.FrozenCopy`) wherever it is called
    without grad in eval mode on the CPU: acting and evaluating, not the PPO update. A policy step ran 1.2x
    (exploration) and 1.35x (navigation) faster at an actor's 2 envs, the exploration stage 1.07x end to end, the
    evaluation 0.99x (docs/results/throughput_cpu_h2/, session 42); false: eagerly everywhere. The two agree to float
    rounding."""
    checkpoint_every: int = 10
    """Learner checkpoints every this many PPO updates (and at each stage end)."""
    send_queue: int = 64
    """Chunks an actor buffers for sending before it drops the oldest (counted)."""
    learner_timeout_s: float = 60.0
    """An actor whose learner's liveliness token has gone stops collecting at once (nobody would receive the data)
    and exits after this many seconds without it; a learner back in time (--resume) is simply carried on with.
    0 waits forever."""
    unfinished_mb: int = 256
    """Bytes the learner keeps of episodes (and walks) whose last chunk has not come; past it, the oldest
    unfinished ones are dropped (counted as `evicted_unfinished`)."""
    inbox_mb: int = 512
    """Bytes of decoded chunks waiting for the learner; past it, arriving chunks are dropped (`inbox_full`)."""
    no_actor_timeout_s: float = 0.0
    """The learner stops (checkpointed; `selfnav learner` exits with 3) after this long with no actor alive (none
    joined yet, or all gone); 0 waits forever, for actors started by hand or restarted by compose."""


@dataclass
class Config:
    preset: str = "paper"
    env: EnvConfig = field(default_factory=EnvConfig)
    rnet: RNetConfig = field(default_factory=RNetConfig)
    memory: MemoryConfig = field(default_factory=MemoryConfig)
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    stages: StageConfig = field(default_factory=StageConfig)
    runtime: RuntimeConfig = field(default_factory=RuntimeConfig)

    def validate(self) -> "Config":
        errs = []
        e, r, m, pp = self.env, self.rnet, self.memory, self.ppo
        if e.width < 16 or e.height < 16:
            errs.append(f"env.width/height must be at least 16, got {e.width}x{e.height}")
        if not 10 <= e.hfov_deg <= 170:
            errs.append(f"env.hfov_deg must be in [10, 170] degrees, got {e.hfov_deg}")
        if e.renderer not in ("tiny", "egl"):
            errs.append(f"env.renderer must be 'tiny' or 'egl', got {e.renderer!r}")
        if e.n_floors not in (1, 2):
            errs.append(f"env.n_floors must be 1 or 2, got {e.n_floors}")
        if not 0 < m.tau < 1:
            errs.append(f"memory.tau must be in (0, 1), got {m.tau}")
        if self.stages.goal_curriculum < 0:
            errs.append(f"stages.goal_curriculum must be at least 0, got {self.stages.goal_curriculum}")
        bad = [k for k in self.stages.train_goals if not isinstance(k, int) or not 0 <= k < self.stages.eval_goals]
        if bad:
            errs.append(f"stages.train_goals must be indices of the eval set's {self.stages.eval_goals} goals, got "
                        f"{bad}")
        if self.stages.train_goals and self.stages.nav_goals != "evalset":
            errs.append("stages.train_goals needs stages.nav_goals=evalset (ours draws its goals from its SMB)")
        if self.stages.curve_every < 0 or self.stages.curve_goals < 1:
            errs.append(f"stages.curve_every must be at least 0 and stages.curve_goals at least 1, got "
                        f"{self.stages.curve_every}, {self.stages.curve_goals}")
        if m.tau_reach is not None and not 0 < m.tau_reach < 1:
            errs.append(f"memory.tau_reach must be null or in (0, 1), got {m.tau_reach}")
        if m.reach_steps < 1:
            errs.append(f"memory.reach_steps must be at least 1, got {m.reach_steps}")
        if m.reach_graph_edges is not None and m.reach_graph_edges < 0:
            errs.append(f"memory.reach_graph_edges must be null or at least 0, got {m.reach_graph_edges}")
        if m.beta_dense < 0:
            errs.append(f"memory.beta_dense must be at least 0, got {m.beta_dense}")
        if m.dense_rule not in DENSE_RULES:
            errs.append(f"memory.dense_rule must be one of {', '.join(DENSE_RULES)}, got {m.dense_rule!r}")
        if m.capacity < 2:
            errs.append(f"memory.capacity must be at least 2, got {m.capacity}")
        if r.k < 1 or r.gamma < 1:
            errs.append(f"rnet.k and rnet.gamma must be at least 1, got {r.k}, {r.gamma}")
        if r.walk_len <= r.gamma * r.k + 1:
            errs.append(f"rnet.walk_len ({r.walk_len}) must exceed gamma*k+1 ({r.gamma * r.k + 1}) to have negatives")
        if not 0 < r.g_width <= 4:
            errs.append(f"rnet.g_width must be in (0, 4], got {r.g_width}")
        if r.sampler not in ("pairs", "groups"):
            errs.append(f"rnet.sampler must be 'pairs' or 'groups', got {r.sampler!r}")
        if r.lr_schedule not in ("constant", "cosine"):
            errs.append(f"rnet.lr_schedule must be 'constant' or 'cosine', got {r.lr_schedule!r}")
        if r.walks_per_batch < 1:
            errs.append(f"rnet.walks_per_batch must be at least 1, got {r.walks_per_batch}")
        if not 2 <= r.group_size <= 2 * r.k + 1 or r.group_size > r.batch:
            errs.append(f"rnet.group_size must be in [2, min(2k+1, batch)], got {r.group_size}")
        if self.policy.waypoint_ahead < 0:
            errs.append(f"policy.waypoint_ahead must be >= 0 (0: the goal's own view), got {self.policy.waypoint_ahead}")
        if not 0 <= self.policy.recent_views <= self.policy.max_age:
            errs.append(f"policy.recent_views must be in 0..policy.max_age ({self.policy.max_age}), got "
                        f"{self.policy.recent_views}")
        if self.policy.d_model % self.policy.heads:
            errs.append(f"policy.d_model ({self.policy.d_model}) must be divisible by policy.heads")
        for name in ("epochs", "navigate_epochs"):
            v = getattr(pp, name)
            if v is not None and not (isinstance(v, int) and v >= 1):
                errs.append(f"ppo.{name} must be a whole number at least 1, got {v}")
        if pp.minibatches < 1 or pp.minibatches > pp.episodes_per_batch:
            errs.append(f"ppo.minibatches must be in 1..episodes_per_batch, got {pp.minibatches}")
        if not 0 < pp.gamma <= 1 or not 0 <= pp.gae_lambda <= 1:
            errs.append("ppo.gamma must be in (0, 1] and ppo.gae_lambda in [0, 1]")
        if pp.navigate_gamma is not None and not 0 < pp.navigate_gamma <= 1:
            errs.append(f"ppo.navigate_gamma must be in (0, 1], got {pp.navigate_gamma}")
        for name in ("lr", "navigate_lr"):
            v = getattr(pp, name)
            if v is not None and not v >= 0:
                errs.append(f"ppo.{name} must be at least 0, got {v}")
        for name in ("clip", "navigate_clip"):
            v = getattr(pp, name)
            if v is not None and not 0 < v < 1:
                errs.append(f"ppo.{name} must be in (0, 1), got {v}")
        if not pp.hindsight_coef >= 0 or pp.hindsight_horizon < 1:
            errs.append(f"ppo.hindsight_coef must be at least 0 and ppo.hindsight_horizon at least 1, got "
                        f"{pp.hindsight_coef}, {pp.hindsight_horizon}")
        if not pp.distance_coef >= 0:
            errs.append(f"ppo.distance_coef must be at least 0, got {pp.distance_coef}")
        if not pp.explorer_kl_coef >= 0:
            errs.append(f"ppo.explorer_kl_coef must be at least 0, got {pp.explorer_kl_coef}")
        if pp.adv_norm not in ("batch", "running"):
            errs.append(f"ppo.adv_norm must be batch or running, got {pp.adv_norm!r}")
        st = self.stages
        if st.explore_policy not in ("smb", "nomem"):
            errs.append(f"stages.explore_policy must be smb or nomem, got {st.explore_policy!r}")
        if st.explore_reward not in ("curiosity", "ec", "oracle_coverage"):
            errs.append(f"stages.explore_reward must be curiosity, ec or oracle_coverage, got {st.explore_reward!r}")
        if st.navigate_policy not in ("smb", "ff"):
            errs.append(f"stages.navigate_policy must be smb or ff, got {st.navigate_policy!r}")
        bad = [r for r in st.navigate_rewards if r not in NAV_REWARDS]
        if bad or not st.navigate_rewards:
            errs.append(f"stages.navigate_rewards must be drawn from {', '.join(NAV_REWARDS)}, got "
                        f"{list(st.navigate_rewards)}")
        if not st.oracle_progress_per_metre >= 0:
            errs.append(f"stages.oracle_progress_per_metre must be >= 0, got {st.oracle_progress_per_metre}")
        if st.nav_init not in ("cnn", "explore", "checkpoint"):
            errs.append(f"stages.nav_init must be cnn, explore or checkpoint, got {st.nav_init!r}")
        if st.nav_goals not in ("memory", "walked", "evalset"):
            errs.append(f"stages.nav_goals must be memory, walked or evalset, got {st.nav_goals!r}")
        if st.explore_updates < 1 or st.navigate_updates < 0:
            errs.append("stages.explore_updates must be at least 1 and stages.navigate_updates at least 0")
        if st.eval_goals < 1 or st.coverage_episodes < 1:
            errs.append("stages.eval_goals and stages.coverage_episodes must be at least 1")
        if self.runtime.chunk_len < 1 or self.runtime.envs_per_actor < 1:
            errs.append("runtime.chunk_len and runtime.envs_per_actor must be at least 1")
        if errs:
            raise ValueError("invalid config:\n  " + "\n  ".join(errs))
        return self

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1, sort_keys=True)

    @staticmethod
    def from_dict(d: dict) -> "Config":
        def build(cls, data, path):
            if not isinstance(data, dict):
                raise ValueError(f"config {path}: expected an object")
            names = {f.name: f for f in dataclasses.fields(cls)}
            unknown = set(data) - set(names)
            if unknown:
                raise ValueError(f"config {path}: unknown field(s) {sorted(unknown)}")
            kw = {}
            for k, v in data.items():
                sub = _SECTIONS.get(k) if cls is Config else None
                if sub is not None:
                    kw[k] = build(sub, v, f"{path}.{k}" if path else k)
                elif isinstance(v, list):
                    kw[k] = tuple(v)
                else:
                    kw[k] = v
            return cls(**kw)

        return build(Config, d, "").validate()


_SECTIONS = {"env": EnvConfig, "rnet": RNetConfig, "memory": MemoryConfig, "policy": PolicyConfig, "ppo": PPOConfig,
             "stages": StageConfig, "runtime": RuntimeConfig}


def preset(name: str) -> Config:
    """The named preset: paper, cpu, quick (the demo: minutes) or tiny (seconds, tests)."""
    if name == "paper":
        return Config(preset="paper").validate()
    if name == "cpu":
        return Config(
            preset="cpu",
            # a 120-degree camera (since session 56): at 64x64 a pixel of a 90-degree view spans 1.4 degrees. Ours-dense
            # on development house 2, seeds 0-2, 16.6 ± 0.8 SPL against 90 degrees' 14.2 ± 1.0 over six (paired +2.2 ±
            # 1.8); on house 14, seeds 0-1, 16.4 / 13.8 against 10.9 ± 0.5 over five (paired +3.5 ± 2.0); R's train
            # accuracy +0.6-0.7 points; R +17%, exploration +22% wall time (docs/results/fov_h2/, fov_h14/)
            env=EnvConfig(width=64, height=64, n_rooms=5, hfov_deg=120),
            # 12 epochs: R's accuracy on fresh walks 0.808 (3) -> 0.863 (6) on house 2, 0.872 (6) -> 0.887 (9) on
            # house 3, where twice the walks or augmentation at 6 epochs' SGD steps scored lower
            # (docs/results/rnet_dev_h2/). The rate decays along half a cosine (since session 29): +0.5 points on house
            # 3 (0.885 -> 0.890) and on house 11 (0.865 -> 0.870) at 9 epochs, same walks; from 0.1 instead of 0.05,
            # 0.892 and 0.870. 12 epochs with the decay (since session 30): 0.896 (97.6% of the label ceiling) and
            # 0.875 (96.2%), +0.5-0.6 over 9 on both houses, for 3.5 more minutes of SGD (rnet_dev_h2/)
            rnet=RNetConfig(g_width=0.25, f_hidden=128, n_walks=24, walk_len=5000, epochs=12, lr=0.05,
                            lr_schedule="cosine", sampler="groups", batch=256),
            memory=MemoryConfig(capacity=400),
            policy=PolicyConfig(max_age=300),
            # navigation at 3x the paper's lr and 2x its clip: 50 updates at its 1e-4 / 0.1 moved the policy by a KL of
            # ~0.002 per update; SPL on house 2, one run each: Supervised 19.5 / 13.8 against 13.9, Ours-dense 18.8
            # against 17.0 / 11.9, within the errors (docs/results/nav_dev_h2/)
            ppo=PPOConfig(episodes_per_batch=4, episode_len=300, minibatches=2, warmup_steps=30, navigate_lr=3e-4,
                          navigate_clip=0.2),
            stages=StageConfig(explore_updates=100, navigate_updates=50, nav_explore_steps=300, nav_steps=300,
                               eval_goals=100, curve_every=10, curve_goals=10),
        ).validate()
    if name == "quick":
        return Config(
            preset="quick",
            env=EnvConfig(width=64, height=64, n_rooms=4),
            rnet=RNetConfig(g_width=0.25, f_hidden=128, n_walks=4, walk_len=2000, epochs=2, lr=0.05,
                            sampler="groups", batch=256),
            memory=MemoryConfig(capacity=200),
            policy=PolicyConfig(max_age=200),
            ppo=PPOConfig(episodes_per_batch=4, episode_len=150, minibatches=2, warmup_steps=20),
            stages=StageConfig(explore_updates=6, navigate_updates=6, nav_explore_steps=150, nav_steps=150,
                               eval_goals=10, coverage_episodes=3),
            runtime=RuntimeConfig(envs_per_actor=2, chunk_len=50, checkpoint_every=3),
        ).validate()
    if name == "tiny":
        return Config(
            preset="tiny",
            env=EnvConfig(width=32, height=32, n_rooms=3),
            rnet=RNetConfig(g_width=0.125, f_hidden=32, n_walks=2, walk_len=200, pairs_per_walk=400, epochs=1,
                            batch=32, lr=0.05),
            memory=MemoryConfig(capacity=64),
            policy=PolicyConfig(d_model=16, heads=2, ffn=32, max_age=40),
            ppo=PPOConfig(episodes_per_batch=2, episode_len=40, minibatches=1, epochs=1, warmup_steps=2),
            stages=StageConfig(explore_updates=1, navigate_updates=1, nav_explore_steps=30, nav_steps=30,
                               eval_goals=3, coverage_episodes=2, curve_every=1, curve_goals=2),
            runtime=RuntimeConfig(envs_per_actor=1, chunk_len=20, checkpoint_every=1),
        ).validate()
    raise ValueError(f"unknown preset {name!r}: choose one of {', '.join(PRESETS)}")


PRESETS = ("paper", "cpu", "quick", "tiny")
"""The preset names, for `preset` and the command line."""


def _json_or_text(value: str):
    try:
        return json.loads(value)
    except json.JSONDecodeError:
        return value


def apply_overrides(cfg: Config, items) -> Config:
    """Apply `SECTION.FIELD=VALUE` items (VALUE read as JSON, else as a string; for a list field, a,b,c too) and
    validate; ValueError names the bad item."""
    d = cfg.to_dict()
    for item in items:
        path, sep, value = item.partition("=")
        section, _, name = path.partition(".")
        if not sep or section not in d or not isinstance(d[section], dict) or name not in d[section]:
            raise ValueError(f"{item!r}: expected SECTION.FIELD=VALUE with a known field")
        v = _json_or_text(value)
        if isinstance(d[section][name], (list, tuple)) and isinstance(v, str):  # a,b,c for a list field
            v = [_json_or_text(part.strip()) for part in v.split(",") if part.strip()]
        elif isinstance(d[section][name], (list, tuple)) and not isinstance(v, list):  # one item of a list field
            v = [v]
        d[section][name] = v
    try:
        return Config.from_dict(d)
    except TypeError as e:
        raise ValueError(str(e)) from None
