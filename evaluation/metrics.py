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
