import json


def test_rnet_train_resume_and_eval_with_the_grouped_sampler(tmp_path, cli):
    out = tmp_path / "r"
    common = ["--preset", "tiny", "--house", "3", "--out", str(out), "--set", "rnet.sampler=groups",
              "--set", "rnet.batch=32"]
    r = cli("rnet", "train", *common, "--set", "rnet.epochs=1")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout.strip().splitlines()[-1])["sampler"] == "groups"
    r = cli("rnet", "train", *common, "--set", "rnet.epochs=2", "--resume")
    assert r.returncode == 0, r.stderr
    hist = json.loads((out / "history.json").read_text())
    assert [h["epoch"] for h in hist] == [1, 2] and all(h["pairs"] > 0 for h in hist)
    r = cli("rnet", "eval", str(out), "--json")
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    assert json.loads((out / "rnet_eval.json").read_text()) == res
    t = res["temporal"]
    assert res["pair_accuracy"] == t["pair_accuracy"] and res["roc_auc"] == t["roc_auc"] and 0 <= t["roc_auc"] <= 1
    # the fresh walks' temporal labels are far from chance for an oracle that knows where each frame was taken
    assert 0.6 < t["label_ceiling"]["pair_accuracy"] <= 1


def test_rnet_train_names_a_bad_sampler(tmp_path, cli):
    r = cli("rnet", "train", "--preset", "tiny", "--house", "3", "--out", str(tmp_path / "r"),
            "--set", "rnet.sampler=triplets")
    assert r.returncode != 0 and "rnet.sampler" in r.stderr


def test_rnet_eval_reads_the_r_of_a_training_run(tmp_path, cli):
    from selfnav.agent.config import preset
    from selfnav.learner.rnet_job import load_rnet
    from selfnav.runtime.runs import run_debug

    run_debug(preset("tiny"), 3, str(tmp_path / "t"), n_actors=1, progress=False, quiet=True)
    net, cfg = load_rnet(str(tmp_path / "t"))
    assert cfg.preset == "tiny" and not net.training
    r = cli("rnet", "eval", str(tmp_path / "t"), "--json")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "t" / "rnet_eval.json").exists()
    rb = json.loads(r.stdout)["reach_by_distance"]
    assert [b["from_m"] for b in rb["buckets"]] == [0.0, 1.0, 2.0, 3.0, 5.0] and sum(b["n"] for b in rb["buckets"])
    for b in rb["buckets"]:  # a stricter threshold never fires more often
        fires = [v for v in b["fires"].values() if v is not None]
        assert all(0 <= v <= 1 for v in fires) and fires == sorted(fires, reverse=True)
    r = cli("rnet", "eval", str(tmp_path / "nothing"))
    assert r.returncode != 0 and "config.json" in r.stderr
