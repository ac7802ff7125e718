"""`selfnav reproduce`: train and evaluate every method on every house with one pipeline, then write the report.

Methods (each a run of `selfnav train` with config overrides; later methods start from ours' earlier stages so
that the stage they differ in is compared on the same footing):

    ours_dense          stages 1-3, navigation rewarded by sparse + dense (ours)
    ours_sparse         ours' R and exploration; navigation rewarded by sparse only
    supervised_nav      ours' R and exploration; feed-forward goal policy rewarded 10 within 1 m of eval goals
    ec                  ours' R; exploration without memory attention, continuous bonus alpha (beta - s)
    no_memory           ours' R; exploration without memory attention, our discrete bonus (ablation)
    supervised_explore  ours' R; our exploration policy rewarded +1 per new 1 m cell (topline)
    sptm                ours' R; a locomotion network trained on random walks; graph from random exploration
    random              uniformly random actions (no training)
    goal_blind          ours_dense's explorer in the navigation phase too, never shown the goal (evaluated, not
                        trained; `eval --goal-blind`): how much of a score comes from moving as the explorer does.
                        Made wherever ours_dense's final checkpoint is; a seed counts as finished without it, and
                        the report has its row when every seed of a house has it
    wrong_goals         ours_dense shown, for each goal, the view of the goal half the eval set away, success still
                        measured at its own goal (`eval --wrong-goals`): what the goal view is worth to it. Made,
                        and reported, as goal_blind is

Finished runs (checkpoints/final.pt) and evaluations (eval.json) are reused when the command is run again; a house
and seed with every method evaluated is reused without its checkpoints. With an archive (`--archive DIR`,
`repro_archive`), each finished house and seed's small results are kept in DIR too and given back to an --out that
lacks them. The evaluations of a house and seed run side by side (`--eval-workers`, `repro_eval`).

With --seeds N, every learned method (and SPTM, whose R is ours') is trained N times with run seeds 0..N-1: seed 0
in house_<h>/<method>, seed s > 0 in house_<h>/seed_<s>/<method>, all evaluated on the house's one eval set; the
report averages over seeds and its errors include the seed-to-seed spread. Random is evaluated once per seed too
(its actions drawn with that seed).
"""

from __future__ import annotations

import contextlib
import glob
import json
import os

from selfnav.agent.config import Config, apply_overrides, preset as make_preset
from selfnav.evaluation.graph_fidelity import graph_report
from selfnav.evaluation.hosts import HOSTS, HostRecorder, load_hosts
from selfnav.evaluation.report import merge_seeds, write_report
from selfnav.evaluation.sptm import train_sptm_job
from selfnav.evaluation.timing import PartTimer
from selfnav.learner.rnet_job import eval_job
from selfnav.runtime.repro_archive import restore_house, save_seed
from selfnav.runtime.repro_eval import ensure_eval_set, eval_path, run_jobs
from selfnav.runtime.runs import EXIT_STOPPED, launch, make_log, run_debug
from selfnav.sim.evalset import EvalSet
from selfnav.storage.atomic import atomic_write_text

NAV_METHODS = ("ours_dense", "ours_sparse", "supervised_nav", "sptm", "random")
REFERENCE_METHODS = ("goal_blind", "wrong_goals")
"""Evaluated from another method's run, not trained, and not needed for a seed to count as finished."""
EXPLORE_METHODS = ("ours_dense", "ec", "no_memory", "supervised_explore")
METHODS = {
    "ours_dense": ({}, None),
    "ours_sparse": ({"stages.navigate_rewards": ["sparse_nav"]}, ("stage_navigate", "navigate")),
    "supervised_nav": ({"stages.navigate_policy": "ff", "stages.navigate_rewards": ["oracle_goal"],
                        "stages.nav_goals": "evalset"}, ("stage_navigate", "navigate")),
    "ec": ({"stages.explore_policy": "nomem", "stages.explore_reward": "ec", "stages.navigate_updates": 0},
           ("stage_explore", "explore")),
    "no_memory": ({"stages.explore_policy": "nomem", "stages.navigate_updates": 0}, ("stage_explore", "explore")),
    "supervised_explore": ({"stages.explore_reward": "oracle_coverage", "stages.navigate_updates": 0},
                           ("stage_explore", "explore")),
}


def method_config(base: Config, overrides: dict) -> Config:
    return apply_overrides(base, _override_items(overrides))


def _override_items(overrides: dict) -> list[str]:
    """A method's overrides as SECTION.FIELD=VALUE items, values in JSON."""
    return [f"{path}={json.dumps(v)}" for path, v in overrides.items()]


def _set_args(items: list[str]) -> list[str]:
    """SECTION.FIELD=VALUE items as a command line's arguments, each behind its --set."""
    return [arg for item in items for arg in ("--set", item)]


class StaleRunError(ValueError):
    """A run folder or eval set under --out was made with another config than this command's."""


def config_mismatch(run: str, cfg: Config) -> list[str]:
    """The config fields (runtime aside) in which the run folder's saved config.json differs from cfg; [] if none or
    if the run has no config yet."""
    path = os.path.join(run, "config.json")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        saved = _flat(Config.from_dict(json.load(f)).to_dict())
    want = _flat(Config.from_dict(json.loads(cfg.to_json())).to_dict())  # the same JSON round trip as the saved one
    return [f"{k}: run has {saved[k]!r}, this command {v!r}" for k, v in want.items() if saved[k] != v]


def _flat(d: dict) -> dict:
    """{"section.field": value} for every section but runtime, and the top-level fields (preset) as they are."""
    out = {sec: v for sec, v in d.items() if not isinstance(v, dict)}
    for sec, fields in d.items():
        if isinstance(fields, dict) and sec != "runtime":
            out.update({f"{sec}.{k}": v for k, v in fields.items()})
    return out


def seed_folder(folder: str, seed: int) -> str:
    """Where seed `seed`'s runs of a house live (seed 0 where single-seed reports always had them)."""
    return folder if seed == 0 else os.path.join(folder, f"seed_{seed}")


def _part(name: str, seed: int) -> str:
    return name if seed == 0 else f"{name} (seed {seed})"


def check_config(name: str, base: Config, folder: str) -> str:
    """The method's run folder in `folder`; StaleRunError if it was made with another config than this command's
    (reusing or resuming it would mix two configs in one report)."""
    run = os.path.join(folder, name)
    diff = config_mismatch(run, method_config(base, METHODS[name][0]))
    if diff:
        raise StaleRunError(f"{run} was trained with another config; use another --out or remove it:\n  " +
                            "\n  ".join(diff))
    return run


def train_method(name: str, base: Config, preset_name: str, house, folder: str, mode: str, actors: int,
                 extra_overrides: list[str], log, timer: PartTimer | None = None, seed: int = 0) -> str:
    run = check_config(name, base, folder)
    if os.path.exists(os.path.join(run, "checkpoints", "final.pt")):
        log(f"{name}: finished run found, reused")
        return run
    fresh = not _resumable(run)  # nothing of an earlier try is kept
    with timer(_part(f"train {name}", seed), fresh=fresh) if timer else contextlib.nullcontext():
        _train(name, base, preset_name, house, folder, run, mode, actors, extra_overrides, log, seed)
    return run


def _resumable(run: str) -> bool:
    """Whether the method's run left a checkpoint to go on from."""
    return os.path.exists(os.path.join(run, "checkpoints", "latest.pt"))


def _train(name, base, preset_name, house, folder, run, mode, actors, extra_overrides, log, seed=0):
    overrides, init = METHODS[name]
    init_arg = None
    if init is not None:
        init_arg = (os.path.join(folder, "ours_dense", "checkpoints", f"{init[0]}.pt"), init[1])
    resume = _resumable(run)
    log(f"{_part(name, seed)}: training ({mode}{', resuming' if resume else ''})")
    if mode == "debug":
        cfg = method_config(base, overrides)
        run_debug(cfg, house, run, n_actors=actors, seed=seed, resume=resume, progress=False, quiet=True,
                  init=init_arg)
    else:
        # the command's own --set overrides first, then the method's (which win)
        args = ["--preset", preset_name, "--house", str(house), *_set_args([*extra_overrides,
                                                                            *_override_items(overrides)])]
        rc = launch(args, run, actors, f"{name}", resume=resume, progress=False, init=init_arg, seed=seed)
        if rc == EXIT_STOPPED:  # Ctrl-C or SIGTERM: the whole reproduction stops (rerun it to go on)
            raise KeyboardInterrupt
        if rc != 0:
            raise RuntimeError(f"{name}: training exited with {rc} (see {run}/log.txt)")


def check_eval_set(folder: str, base: Config) -> str:
    """The house's eval set path; an existing set must have the config's number of goals."""
    es_path = os.path.join(folder, "evalset.npz")
    if os.path.exists(es_path):
        n = len(EvalSet.load(es_path))
        if n != base.stages.eval_goals:
            raise StaleRunError(f"{es_path} has {n} goals, this command's config stages.eval_goals="
                                f"{base.stages.eval_goals}; use another --out or remove it")
    return es_path


CURVE_METHODS = ("ours_dense", "ours_sparse", "supervised_nav")


def evaluate_seed(folder: str, house, base: Config, log, timer: PartTimer | None, es_path: str, seed: int = 0,
                  workers: int = 1) -> tuple[dict, dict]:
    """Every method's eval.json in `folder` (one house and seed) on the eval set es_path, and the learning curves of
    the navigation methods trained with snapshots (stages.curve_every): SPL and success of each snapshot on the first
    stages.curve_goals goals of the eval set, cached in <method>/curve.json. What is missing is made, in `workers`
    processes (`repro_eval`); agents draw their actions with `seed`. Returns ({method: eval result},
    {method: {update: {spl, success}}})."""
    ensure_eval_set(es_path, house, base)  # here, before two workers could both make it
    small = os.path.join(os.path.dirname(es_path), "evalset_curve.npz")
    if not os.path.exists(small):
        EvalSet.load(es_path).head(base.stages.curve_goals).save(small)
    methods = sorted(set(NAV_METHODS) | set(EXPLORE_METHODS))
    evals = [("eval", folder, m) for m in methods if not os.path.exists(eval_path(folder, m))]
    if os.path.exists(os.path.join(folder, "ours_dense", "checkpoints", "final.pt")):
        evals += [("eval", folder, m) for m in REFERENCE_METHODS if not os.path.exists(eval_path(folder, m))]
    curves, snaps = _cached_curves(folder), []  # a seed restored from an archive has its curves and no snapshots
    for name in CURVE_METHODS:
        found = sorted(glob.glob(os.path.join(folder, name, "checkpoints", "curve_*.pt")))
        if found:
            curves.setdefault(name, {})
            snaps += [("curve", folder, name, p) for p in found if str(_snapshot_update(p)) not in curves[name]]
    # longest first: a navigation evaluation takes minutes, a snapshot about one, a coverage-only one seconds
    nav = NAV_METHODS + REFERENCE_METHODS
    jobs = [j for j in evals if j[2] in nav] + snaps + [j for j in evals if j[2] not in nav]

    def done(job, res, seconds):
        if job[0] == "curve":
            curves[job[2]][str(_snapshot_update(job[3]))] = res
            atomic_write_text(os.path.join(folder, job[2], "curve.json"), json.dumps(curves[job[2]], indent=1))
        log(f"{_part(job[2], seed)}: {'evaluated' if job[0] == 'eval' else os.path.basename(job[3])} "
            f"in {seconds:.0f} s")

    if jobs:
        log(f"{_part('evaluating', seed)}: {len(evals)} methods and {len(snaps)} curve snapshots, "
            f"{min(workers, len(jobs))} at a time")
        with timer(_part("evaluate", seed)) if timer else contextlib.nullcontext():
            run_jobs(jobs, workers, done, house=house, base=base, es_path=es_path, curve_es_path=small, seed=seed,
                     navigate_methods=nav)
    return load_evals(folder), curves


def load_evals(folder: str) -> dict:
    """{method: eval result} of one house and seed, every method evaluated (and the reference methods that are)."""
    out = {}
    for name in sorted(set(NAV_METHODS) | set(EXPLORE_METHODS) | set(REFERENCE_METHODS)):
        if name in REFERENCE_METHODS and not os.path.exists(eval_path(folder, name)):
            continue
        with open(eval_path(folder, name)) as f:
            out[name] = json.load(f)
    return out


def merge_house(per_seed: list[dict], log, house) -> dict:
    """One house's {method: result merged over its seeds}; a reference method some seeds lack is left out (said)."""
    out = {}
    for m in sorted({k for res in per_seed for k in res}):
        have = [res[m] for res in per_seed if m in res]
        if len(have) < len(per_seed):
            log(f"house {house}: {m} evaluated for {len(have)} of {len(per_seed)} seeds; left out of the report")
            continue
        out[m] = merge_seeds(have)
    return out


def rnet_quality(folder: str, log, quiet: bool, timer: PartTimer | None = None, seed: int = 0,
                 cached_only: bool = False) -> dict | None:
    """`selfnav rnet eval` of ours' R (stage 1 of this house and seed) on fresh random walks, cached in
    ours_dense/rnet_eval.json: temporal pair accuracy against its label ceiling, ROC AUC, geodesic-labelled pairs.
    cached_only: None when it has not been measured."""
    run = os.path.join(folder, "ours_dense")
    path = os.path.join(run, "rnet_eval.json")
    if not os.path.exists(path):
        if cached_only:
            return None
        log(f"{_part('ours_dense', seed)}: evaluating R on fresh walks")
        with timer(_part("eval rnet", seed)) if timer else contextlib.nullcontext():
            eval_job(run, quiet=quiet)  # writes rnet_eval.json
    with open(path) as f:
        res = json.load(f)
    return {"pair_accuracy": res["temporal"]["pair_accuracy"], "roc_auc": res["temporal"]["roc_auc"],
            "label_ceiling": res["temporal"]["label_ceiling"]["pair_accuracy"],
            "geodesic_accuracy": res["geodesic"].get("pair_accuracy"), "geodesic_auc": res["geodesic"].get("roc_auc")}


def _cached_curves(folder: str) -> dict:
    """The learning curves `learning_curves` has already measured in one house/seed folder (none are made)."""
    out = {}
    for name in CURVE_METHODS:
        path = os.path.join(folder, name, "curve.json")
        if os.path.exists(path):
            with open(path) as f:
                out[name] = json.load(f)
    return out


def _snapshot_update(path: str) -> int:
    return int(os.path.basename(path)[len("curve_"):-len(".pt")])


def memory_graph(folder: str, log, timer: PartTimer | None = None, cached_only: bool = False) -> dict | None:
    """`selfnav graph` of ours (its R and exploration policy build the graph the dense reward is measured on):
    the per-episode means, cached in ours_dense/graph.json. cached_only: None when it has not been measured."""

    out = os.path.join(folder, "ours_dense", "graph.json")
    if not os.path.exists(out):
        if cached_only:
            return None
        log("ours_dense: measuring its memory graph")
        with timer("eval memory graph") if timer else contextlib.nullcontext():
            res = graph_report(os.path.join(folder, "ours_dense"))
        atomic_write_text(out, json.dumps(res, indent=1))
    with open(out) as f:
        return json.load(f)["mean"]


def _setup(out: str, preset_name: str, overrides, quiet: bool):
    """The reproduction's log (in `out`) and the config every method starts from."""
    base = make_preset(preset_name)
    return make_log(out, quiet), apply_overrides(base, overrides) if overrides else base


def seed_finished(sf: str) -> bool:
    """Every method of one house and seed is evaluated (its eval.json written)."""
    return all(os.path.exists(os.path.join(sf, name, "eval.json")) for name in set(NAV_METHODS) | set(EXPLORE_METHODS))


def reproduce(preset_name: str, houses: list, out: str, mode: str = "zenoh", actors: int = 2,
              overrides: list[str] | None = None, quiet: bool = False, seeds: int = 1,
              report_only: bool = False, archive: str | None = None, eval_workers: int = 1) -> dict:
    """Train and evaluate every method of every house and seed (finished parts reused), then write the report.
    report_only: train and evaluate nothing; the report covers the house and seed pairs already evaluated in full
    (with their cached learning curves and memory graphs), for a reproduction still running or stopped.
    archive: a folder that keeps each finished house and seed's small results (`repro_archive`) and gives back
    those `out` lacks, so that a reproduction whose run folders were lost goes on from its finished seeds.
    eval_workers: evaluations run at once, one torch thread each (`repro_eval`)."""
    if report_only:
        return _report_so_far(preset_name, houses, out, overrides, quiet, seeds)
    os.makedirs(out, exist_ok=True)
    log, base = _setup(out, preset_name, overrides, quiet)
    all_results, timings, graphs, curves, rnet, hosts = {}, {}, {}, {}, {}, {}
    recorder = HostRecorder(base)  # one record per house, stamped when its work starts
    for house in houses:
        folder = os.path.join(out, f"house_{house}")
        os.makedirs(folder, exist_ok=True)
        if archive is not None:
            restored = restore_house(os.path.join(archive, f"house_{house}"), folder)
            if restored:
                log(f"house {house}: {len(restored)} files of finished seeds taken from the archive {archive}")
        timer = PartTimer(os.path.join(folder, "timings.json"))
        es_path = check_eval_set(folder, base)  # before hours of training, not after
        load_hosts(os.path.join(folder, HOSTS))  # a malformed file is named now, not after hours of training
        if not all(seed_finished(seed_folder(folder, s)) for s in range(seeds)):  # this machine times parts here
            host, measured = recorder.record(os.path.join(folder, HOSTS))
            if measured:
                log(f"host: {host['cpu']}, {host['cores']} cores, torch {host['torch_cpu']}, g "
                    f"{host['g_frames_per_s']:.0f} frames/s forward and backward on one thread")
        per_seed = []
        for seed in range(seeds):
            sf = seed_folder(folder, seed)
            if seed_finished(sf):  # its checkpoints may be gone (an archive's seed): nothing is trained again
                for name in METHODS:
                    check_config(name, base, sf)
                log(f"{_part(f'house {house}', seed)}: every method evaluated already, reused")
            else:
                train_seed(house, base, preset_name, sf, mode, actors, overrides or [], log, timer, seed, quiet)
            res, seed_curves = evaluate_seed(sf, house, base, log, timer, es_path, seed, eval_workers)
            per_seed.append(res)
            curves.setdefault(str(house), []).append(seed_curves)
            rnet.setdefault(str(house), []).append(rnet_quality(sf, log, quiet, timer, seed))
            if seed == 0:  # measured on seed 0's checkpoints, while they are here
                graphs[str(house)] = memory_graph(folder, log, timer)
            if archive is not None:
                n = len(save_seed(folder, sf, os.path.join(archive, f"house_{house}")))
                log(f"{_part(f'house {house}', seed)}: {n} result files kept in the archive {archive}")
        all_results[str(house)] = merge_house(per_seed, log, house)
        timings[str(house)] = timer.parts
        hosts[str(house)] = load_hosts(os.path.join(folder, HOSTS))
    report = write_report(out, base, all_results, timings, graphs, curves, rnet, hosts)
    log(f"report written to {os.path.join(out, 'report.md')}")
    return report


def train_seed(house, base: Config, preset_name: str, sf: str, mode: str, actors: int, overrides: list[str], log,
               timer: PartTimer, seed: int, quiet: bool) -> None:
    """Every method of one house and seed trained in `sf` (finished runs reused), SPTM's locomotion network too."""
    for name in METHODS:
        train_method(name, base, preset_name, house, sf, mode, actors, overrides, log, timer, seed)
    sptm_out = os.path.join(sf, "sptm")
    if not os.path.exists(os.path.join(sptm_out, "sptm.pt")):
        log(f"{_part('sptm', seed)}: training the locomotion network")
        with timer(_part("train sptm", seed)):
            train_sptm_job(house, base, os.path.join(sf, "ours_dense", "checkpoints", "stage_explore.pt"),
                           sptm_out, seed=seed, quiet=quiet)


def _report_so_far(preset_name, houses, out, overrides, quiet, seeds) -> dict:
    if not os.path.isdir(out):
        raise FileNotFoundError(f"{out}: no such folder (nothing reproduced there yet)")
    log, base = _setup(out, preset_name, overrides, quiet)
    all_results, timings, graphs, curves, rnet, hosts = {}, {}, {}, {}, {}, {}
    for house in houses:
        folder = os.path.join(out, f"house_{house}")
        done = [s for s in range(seeds) if seed_finished(seed_folder(folder, s))]
        log(f"house {house}: seeds evaluated in full: {done or 'none'}")
        if not done:
            continue
        es_path = check_eval_set(folder, base)
        per_seed = [load_evals(seed_folder(folder, s)) for s in done]
        all_results[str(house)] = merge_house(per_seed, log, house)
        curves[str(house)] = [_cached_curves(seed_folder(folder, s)) for s in done]
        rnet[str(house)] = [q for s in done if (q := rnet_quality(seed_folder(folder, s), log, quiet,
                                                                   cached_only=True)) is not None]
        if (g := memory_graph(folder, log, cached_only=True)) is not None:
            graphs[str(house)] = g
        timings[str(house)] = PartTimer(os.path.join(folder, "timings.json")).parts
        hosts[str(house)] = load_hosts(os.path.join(folder, HOSTS))
    if not all_results:
        raise FileNotFoundError(f"{out}: no house has a seed with every method evaluated yet")
    report = write_report(out, base, all_results, timings, graphs, curves, rnet, hosts)
    log(f"report of the finished parts written to {os.path.join(out, 'report.md')}")
    return report
