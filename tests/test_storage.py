import os

from selfnav.storage.atomic import atomic_write_text, remove_stale_tmp, trim_jsonl


def test_trim_jsonl_keeps_the_first_rows_and_moves_the_rest_aside(tmp_path):
    path, orphans = str(tmp_path / "m.jsonl"), str(tmp_path / "o.jsonl")
    open(path, "w").write('{"u": 1}\n{"u": 2}\n{"u": 3}\n{"u": 4')  # the last line torn by a kill
    assert trim_jsonl(path, 2, orphans) == 2
    assert open(path).read() == '{"u": 1}\n{"u": 2}\n'
    assert open(orphans).read() == '{"u": 3}\n{"u": 4\n'
    assert trim_jsonl(path, 2, orphans) == 0 and trim_jsonl(str(tmp_path / "none.jsonl"), 0, orphans) == 0
    assert trim_jsonl(path, 0, orphans) == 2 and open(path).read() == ""
    assert open(orphans).read().count("\n") == 4  # appended, earlier orphans kept


def test_remove_stale_tmp_deletes_only_the_temporary_files(tmp_path):
    atomic_write_text(str(tmp_path / "a.json"), "{}")
    open(tmp_path / ".tmp-x1a.json", "w").write("torn")
    open(tmp_path / "tmp-not-ours", "w").write("kept")
    assert remove_stale_tmp(str(tmp_path)) == [".tmp-x1a.json"]
    assert sorted(os.listdir(tmp_path)) == ["a.json", "tmp-not-ours"]
    assert remove_stale_tmp(str(tmp_path / "missing")) == []


def test_a_progress_bar_writes_plain_lines_to_a_file():
    import io

    from selfnav.storage.progress import progress_bar

    out = io.StringIO()  # not a terminal: no redraws, whole lines
    with progress_bar(total=3, desc="work", unit="item", stream=out, file_every_s=0.0) as bar:
        for _ in range(3):
            bar.update(1)
    text = out.getvalue()
    assert "\r" not in text and "\x1b" not in text
    lines = text.splitlines()
    assert lines and all(line.startswith("work:") for line in lines)
    assert "3/3" in lines[-1]


def test_a_progress_bar_redraws_in_a_terminal():
    import io

    from selfnav.storage.progress import progress_bar

    class Tty(io.StringIO):
        def isatty(self):
            return True

    out = Tty()
    with progress_bar(total=2, desc="work", stream=out, mininterval=0) as bar:
        bar.update(2)
    assert "\r" in out.getvalue()
