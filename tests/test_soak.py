from selfnav.runtime.soak import summarise


def _s(t, rss, steps, stage="explore"):
    return {"t_s": t, "rss_mb": rss, "env_steps": steps, "stage": stage, "update": 1, "dropped": {}}


def test_summary_measures_growth_after_warmup_and_steps_per_second():
    samples = [_s(10, {"learner": 50.0}, 0, "rnet"), _s(20, {"learner": 100.0}, 100, "rnet"),
               _s(30, {"learner": 200.0, "actor a0": 80.0}, 200), _s(40, {"learner": 210.0, "actor a0": 80.0}, 700),
               _s(50, {"learner": 220.0, "actor a0": 84.0}, 1200)]
    s = summarise(samples, warmup_frac=0.2)
    # warm-up ends at the first policy-stage sample after 20% of 50 s: t = 30
    assert s["warmup_s"] == 30 and s["env_steps_per_s_after_warmup"] == 50.0
    assert s["processes"]["learner"] == {"rss_mb_after_warmup": 200.0, "rss_mb_end": 220.0, "rss_mb_max": 220.0,
                                         "growth_pct": 10.0}
    assert s["processes"]["actor a0"]["growth_pct"] == 5.0 and s["max_growth_pct"] == 10.0
    assert "error" in summarise(samples[:2]) and "error" in summarise(samples[:2] + [_s(60, {}, 0, "rnet")])
