"""`make mutation`'s report: mutmut's verdicts per module, the kill ratio against the 85% target, and every survivor
with its one-line diff and its explanation from tests/mutation_explained.json (or "UNEXPLAINED"): "mutants" maps a
mutant's name to one line; each of "rules" explains every survivor whose name matches `name` and whose diff (`- old
-> + new`) matches `diff` (regular expressions), so that one kind of equivalent mutant is explained once.

    python tests/mutation_report.py [--out docs/mutation.md]   (run from the repository root, after `mutmut run`)
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
from collections import Counter, defaultdict

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MUTMUT = os.path.join(os.path.dirname(sys.executable), "mutmut")
TARGET = 0.85
KILLED = {"killed", "timeout", "segfault"}  # the tests noticed: a mutant that hangs or crashes them is caught
EXPLAINED = os.path.join(ROOT, "tests", "mutation_explained.json")


def verdicts() -> dict[str, str]:
    out = subprocess.run([MUTMUT, "results", "--all", "true"], cwd=ROOT, capture_output=True, text=True, check=True)
    rows = {}
    for line in out.stdout.splitlines():
        m = re.match(r"\s*(\S+): (.+)$", line)
        if m:
            rows[m.group(1)] = m.group(2).strip()
    if not rows:
        raise SystemExit("mutmut reported no mutants: run `mutmut run` first (make mutation does)")
    return rows


def module_of(name: str) -> str:
    return name.split(".x_")[0].split(".xǁ")[0]


def diff_of(name: str) -> tuple[str, str]:
    """The mutated lines of a mutant: (old, new)."""
    out = subprocess.run([MUTMUT, "show", name], cwd=ROOT, capture_output=True, text=True).stdout
    minus = [ln[1:].strip() for ln in out.splitlines() if ln.startswith("-") and not ln.startswith("---")]
    plus = [ln[1:].strip() for ln in out.splitlines() if ln.startswith("+") and not ln.startswith("+++")]
    return " / ".join(minus), " / ".join(plus)


def explain(name: str, old: str, new: str, explained: dict) -> str | None:
    if name in explained.get("mutants", {}):
        return explained["mutants"][name]
    for rule in explained.get("rules", []):
        if re.search(rule.get("name", ""), name) and re.search(rule.get("diff", ""), f"- {old} -> + {new}"):
            return rule["why"]
    return None


def report(rows: dict[str, str], explained: dict[str, str]) -> tuple[str, bool]:
    per = defaultdict(Counter)
    for name, v in rows.items():
        per[module_of(name)][v] += 1
    lines = ["# Mutation testing", "", "Written by `make mutation` (mutmut 3.10, `tests/mutation_report.py`); the modules "
             "and tests are `[tool.mutmut]` in pyproject.toml. A mutant counts as killed when a test failed, hung or "
             "crashed; `no tests` means no selected test runs the mutated function.", "",
             "| module | mutants | killed | survived | no tests | killed % |", "|---|---|---|---|---|---|"]
    tot = Counter()
    for mod in sorted(per):
        c = per[mod]
        n, k = sum(c.values()), sum(c[v] for v in KILLED)
        tot += c
        lines.append(f"| {mod} | {n} | {k} | {c['survived']} | {c['no tests']} | {100 * k / n:.1f} |")
    n, k = sum(tot.values()), sum(tot[v] for v in KILLED)
    ratio = k / n
    lines.append(f"| **all** | {n} | {k} | {tot['survived']} | {tot['no tests']} | **{100 * ratio:.1f}** |")
    unchecked = sum(1 for v in rows.values() if v == "not checked")
    if unchecked:  # (mutmut marks every mutant so when the tests change: a partial rerun is not a result)
        return (f"# Mutation testing\n\nIncomplete: {unchecked} of {len(rows)} mutants not checked; run `make "
                f"mutation` in full.\n", False)
    survivors = sorted(name for name, v in rows.items() if v not in KILLED)
    diffs = {s: diff_of(s) for s in survivors}
    why = {s: explain(s, *diffs[s], explained) for s in survivors}
    unexplained = [s for s in survivors if why[s] is None]
    lines += ["", f"Target: at least {100 * TARGET:.0f}% killed, every survivor explained. "
              f"{'Met' if ratio >= TARGET and not unexplained else 'Not met'}: {100 * ratio:.1f}% killed, "
              f"{len(unexplained)} survivors unexplained.", "", "## Survivors", ""]
    for s in survivors:
        old, new = (d[:110] for d in diffs[s])
        lines.append(f"- `{s}` ({rows[s]}): `{old}` -> `{new}`. {why[s] or '**UNEXPLAINED**'}")
    return "\n".join(lines) + "\n", ratio >= TARGET and not unexplained


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None, help="write the report here (default: print it)")
    a = ap.parse_args(argv)
    explained = json.load(open(EXPLAINED)) if os.path.exists(EXPLAINED) else {}
    text, ok = report(verdicts(), explained)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)
        status = next((line for line in text.splitlines() if line.startswith(("Target:", "Incomplete:"))), "")
        print(f"wrote {a.out}: {status}")
    else:
        print(text)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
