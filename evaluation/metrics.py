"""The paper's navigation and exploration metrics, as pure functions (section 4)."""

from __future__ import annotations

import numpy as np

DISTANCE_BUCKETS = (0.0, 2.5, 5.0, 7.5, 10.0, 15.0, float("inf"))


def success_rate(success) -> float:
    s = np.asarray(success, bool)
    return float(s.mean()) if len(s) else float("nan")


def goal_columns(records) -> tuple[list, list, list]:
    """(success, shortest_m, walked_m) of the protocol's per-goal records, as three lists."""
    return ([r["success"] for r in records], [r["shortest_m"] for r in records], [r["walked_m"] for r in records])


def spl_terms(success, shortest, walked) -> np.ndarray:
    """Per goal: s_i l_i / max(l_i, d_i); a goal with l_i = 0 counts as 1 when reached."""
    s = np.asarray(success, bool)
    l, d = np.asarray(shortest, float), np.asarray(walked, float)
    denom = np.maximum(l, d)
    ratio = np.where(denom > 0, l / np.where(denom > 0, denom, 1.0), 1.0)
    return np.where(s, ratio, 0.0)


def spl(success, shortest, walked) -> float:
    """SPL = 1/N sum_i s_i l_i / max(l_i, d_i) (Anderson et al. 2018): l_i the shortest path from where the agent
    was when goal i was given, d_i the length it walked. A goal with l_i = 0 counts as 1 when reached."""
    terms = spl_terms(success, shortest, walked)
    return float(np.mean(terms)) if len(terms) else float("nan")


def standard_error(values) -> float | None:
    """Standard error of the mean of `values` (sample std / sqrt n); None with fewer than two values."""
    v = np.asarray(values, float)
    return float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1 else None


def seeded_standard_error(per_seed: list) -> float | None:
    """Standard error of the mean over several training seeds evaluated on the same items (the goals of one eval
    set, or coverage episodes): sqrt(SE_items^2 + SE_seeds^2), with SE_items over each item's mean across seeds and
    SE_seeds over the seeds' means, so the error holds both the sampling of goals and the seed-to-seed spread.
    One seed: the items' error alone. per_seed: one list of per-item values per seed."""
    per_seed = [np.asarray(v, float) for v in per_seed if len(v)]
    if len(per_seed) == 1:
        return standard_error(per_seed[0])
    if len(per_seed) == 0:
        return None
    if len({len(v) for v in per_seed}) == 1:
        se_items = standard_error(np.mean(per_seed, axis=0))
    else:  # unpaired items: pool them
        se_items = standard_error(np.concatenate(per_seed))
    se_seeds = standard_error([v.mean() for v in per_seed])
    return float(np.hypot(se_items or 0.0, se_seeds))


def margin_se(a, b, se_a, se_b, k: float = 1.0) -> float | None:
    """(a - k b) in units of its standard error (a and b independent); None when a value or an error is missing."""
    if None in (a, b, se_a, se_b):
        return None
    se = float(np.hypot(se_a, k * se_b))
    return None if se == 0 else (a - k * b) / se


def paired_ratio_se(a, b) -> tuple[float, float]:
    """mean(a) / mean(b) over paired units (e.g. houses) and its standard error by the delta method.

    var(r) ~ (var_a - 2 r cov_ab + r^2 var_b) / (n mean(b)^2); the error is nan for fewer than 2 units.
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape or a.ndim != 1 or len(a) == 0:
        raise ValueError(f"paired_ratio_se needs two equal-length 1-d samples, got shapes {a.shape} and {b.shape}")
    ratio = float(a.mean() / b.mean())
    if len(a) < 2:
        return ratio, float("nan")
    cov = np.cov(a, b)  # (n - 1) denominators
    var = (cov[0, 0] - 2 * ratio * cov[0, 1] + ratio ** 2 * cov[1, 1]) / (len(a) * b.mean() ** 2)
    return ratio, float(np.sqrt(max(var, 0.0)))


def breakdown(success, shortest, walked, buckets=DISTANCE_BUCKETS) -> list[dict]:
    """Success and SPL per bucket of start-goal shortest distance, with the histogram count."""
    s, l, d = np.asarray(success, bool), np.asarray(shortest, float), np.asarray(walked, float)
    out = []
    for lo, hi in zip(buckets[:-1], buckets[1:]):
        m = (l >= lo) & (l < hi)
        out.append({"from_m": lo, "to_m": hi if np.isfinite(hi) else None, "count": int(m.sum()),
                    "success": success_rate(s[m]) if m.any() else None,
                    "spl": spl(s[m], l[m], d[m]) if m.any() else None})
    return out
