"""SNePS 2's own SNePSLOG demos (``$SNEPS_HOME/demo/snepslog``), run here unedited and in
SNePS 2.8 itself (SBCL, on the core ``snarpy sneps-build`` makes), each query's answers
compared (``sneps28.compare``). ``DIFFERENT`` lists the queries where this KL answers
otherwise, and why (the README says the same). The README's table is checked against
the counts SNePS and this KL give now; ``python tests/sneps28.py`` prints them.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from sneps28 import REFUSED, compare, demo, demos, table

from snarpy.errors import SnarpyError
from snarpy.kl import KL

_INTRO = "rule introduction: this KL proves it, SNePS 2.8 does not"
DIFFERENT = {
    ("ruleintro.snlog", 32): _INTRO + " (its demo: 'should work, but the code doesn't')",
    ("ruleintro.snlog", 67): "follows from line 32's rule, which SNePS 2.8 does not prove",
    ("theorems.snlog", 6): "same theorem: SNePS keeps (p or p) as andor(1,2){p}, here or{p}",
    **{("theorems.snlog", n): _INTRO for n in (10, 14, 26, 38, 46, 54, 58, 66, 70, 74)},
}
README = Path(__file__).resolve().parents[2] / "README.md"


#: The demos that run in both (every other one is in ``sneps28.REFUSED``)
COMPARED = ["blackbeard1", "blackbeard2", "blackbeard3", "duck", "example2", "example3",
            "example4", "example5", "jobspuzzle", "meetings", "pegasus", "ruleintro",
            "socrates", "sourcedMeetings", "steamroller", "theorems", "uvbr"]


@pytest.mark.parametrize("name", [n + ".snlog" for n in COMPARED])
def test_each_demo_agrees_with_sneps_except_where_said(name):
    for line, (ours, theirs) in compare(name).items():
        if (name, line) in DIFFERENT:
            assert ours != theirs, f"{name}:{line} agrees now: update DIFFERENT"
        else:
            assert ours == theirs, f"{name}:{line}"


def test_every_demo_is_compared_or_refused_with_a_reason():
    assert sorted(demos()) == sorted([n + ".snlog" for n in COMPARED] + list(REFUSED))
    for name in demos():
        if name in REFUSED:
            with pytest.raises(SnarpyError, match=r"\.snlog:\d+:\d+: "):
                KL().load(demo(name))  # one line naming file, line and column


def _readme_rows() -> list[tuple[list[str], int, int]]:
    section = README.read_text().split("### Against SNePS 2.8", 1)[1].split("\n## ", 1)[0]
    rows = []
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[1].isdigit():
            names = re.sub(r"\(.*", "", cells[0]).replace(",", " ").split()
            agreeing = int(cells[2].split()[0]) if cells[2] else 0
            rows.append(([n + ".snlog" for n in names], int(cells[1]), agreeing))
    return rows


def test_the_readme_table_counts_what_the_demos_give_now():
    counts = table()
    rows = _readme_rows()
    assert sorted(n for names, _, _ in rows for n in names) == sorted(counts)
    for names, queries, agreeing in rows:
        assert (queries, agreeing) == (sum(counts[n][0] for n in names),
                                       sum(counts[n][1] for n in names)), names
    total = re.search(r"In all, (\d+) queries in (\d+) demos that run in both, (\d+) agreeing",
                      README.read_text())
    assert total and tuple(map(int, total.groups())) == (
        sum(q for q, _ in counts.values()), sum(q > 0 for q, _ in counts.values()),
        sum(a for _, a in counts.values()))
