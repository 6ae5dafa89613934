"""KL benchmark: load and query times as the knowledge base grows.

For N in 10^3, 10^4, 10^5 ground assertions (``edge(nI, nJ)`` and ``p0(cI)`` facts plus a
handful of rules) it measures:

- ``load_s``: parsing and asserting the whole SNePSLOG text with ``KL.execute``
  (wall seconds; ``load_cpu_s``, extra, is the process's CPU seconds for the same, which
  is what the wall figure approaches on an otherwise idle machine);
- ``rule_query_ms``: a one-step rule query (``q(cK)?`` through ``all(x)(p0(x) => q(x))``),
  the median over fresh constants so that no query is answered by an earlier one;
- ``chain10_query_ms``: a 10-step chain (``p10(cK)?`` through ``p0 => p1 => ... => p10``);
- ``growth_1e4_to_1e5``: rule_query_ms at 10^5 over that at 10^4 (1 means flat);
- ``closure_1000_s``: ``path(n0, ?z)?`` over a 1,000-node ``edge`` chain with the
  recursive rules ``edge => path`` and ``path(x,y) and edge(y,z) => path(x,z)``
  (999 answers), in a fresh KL;
- ``read_10k_lines_s``: reading (parsing, not running) a 10,000-line SNePSLOG file of
  comment runs, blank lines and mixed statements (rules, connectives, queries), which
  must be linear in the file's size (issue 11: runs of comments once made it exponential);
- ``andor_query_ms``: CPU milliseconds of a query that an ``andor(2,2)`` over n members
  (n = 5 and 50) answers from n-2 members known false (``m{n}(cK)?`` through
  ``all(x)(andor(2,2){m1(x),...,m{n}(x)})``, median over fresh constants), and
  ``andor_growth_5_to_50``, the one over the other: inference counts the members
  (issue 11), so the cost grows in proportion to n (10 for 10 times the members);
- ``avoid_cycle_us`` (extra): one believe / ask_bindings / disbelieve-all cycle of the
  paper's avoid loop, the KL's share of one avoid step;
- ``closure_100_doubly_recursive_s`` (extra): over 100 nodes, with transitivity written
  ``path(x,y) and path(y,z) => path(x,z)``, which tables every node's closure
  (about 500,000 derived paths), so it is quadratic by nature.

Targets (issue 3): load 10^5 <= 3 s, rule query <= 5 ms at every size, growth <= 2,
closure over 1,000 nodes <= 2 s; reading 10^4 lines well under 1 s; andor growth from
5 to 50 members <= 10 (linear; it was 14 when every member's clause counted the others
on its own). ``--json`` prints
one JSON object; ``--quick`` skips 10^5 and the doubly recursive closure.
"""

from __future__ import annotations

import argparse
import gc
import json
import statistics
import sys
import time

from snarpy.kl import KL

RULES = "all(x)(p0(x) => q(x)).\n" + "".join(
    f"all(x)(p{i}(x) => p{i + 1}(x)).\n" for i in range(10)
)


def kb_text(n: int) -> str:
    half = n // 2
    facts = [f"edge(n{i}, n{i + 1}).\n" for i in range(half)]
    facts += [f"p0(c{i}).\n" for i in range(n - half)]
    return RULES + "".join(facts)


def timed_queries(kl: KL, queries: list[str], clock=time.perf_counter) -> float:
    times = []
    for q in queries:
        t0 = clock()
        answers = kl.ask(q)
        times.append(clock() - t0)
        assert answers, q
    return statistics.median(times) * 1000


def one_size(n: int) -> tuple[float, float, float, float]:
    kl = KL()
    text = kb_text(n)
    gc.collect()
    t0, c0 = time.perf_counter(), time.process_time()
    kl.execute(text)
    load, cpu = time.perf_counter() - t0, time.process_time() - c0
    m = n - n // 2
    step = max(1, m // 50)
    rule = timed_queries(kl, [f"q(c{k})?" for k in range(0, m, step)][:50])
    chain = timed_queries(kl, [f"p10(c{k})?" for k in range(1, m, step)][:50])
    return load, cpu, rule, chain


def closure(n: int, doubly: bool) -> float:
    kl = KL()
    rec = "path(x,y) and path(y,z)" if doubly else "path(x,y) and edge(y,z)"
    kl.execute(
        "".join(f"edge(n{i}, n{i + 1}).\n" for i in range(n - 1))
        + "all(x,y)(edge(x,y) => path(x,y)).\n"
        + f"all(x,y,z)(({rec}) => path(x,z)).\n"
    )
    t0 = time.perf_counter()
    answers = kl.ask("path(n0, ?z)")
    dt = time.perf_counter() - t0
    assert len(answers) == n - 1, len(answers)
    return dt


def mixed_text(lines: int) -> str:
    """``lines`` lines of SNePSLOG: runs of ``;;;`` comments and blank lines between
    statements that are not plain facts (the fast path would hide a slow reader)."""
    block = [";;; a header", ";;; of comments", "", "", "p{i}(a) or q{i}(a).",
             "; a comment", "~q{i}(a).", "", "all(x)(p{i}(x) => r{i}(x)).", "p{i}(?x)?"]
    out = []
    i = 0
    while len(out) < lines:
        out += [b.format(i=i) for b in block]
        i += 1
    return "\n".join(out[:lines]) + "\n"


def read_lines_s(lines: int = 10_000) -> float:
    """Seconds to read (parse) ``mixed_text(lines)``."""
    kl = KL()
    text = mixed_text(lines)
    t0 = time.perf_counter()
    statements = kl.reader.program(text)
    dt = time.perf_counter() - t0
    assert len(statements) == 4 * lines // 10, len(statements)
    return dt


def andor_query_ms(n: int, queries: int = 20) -> float:
    """Median milliseconds of CPU for ``m{n}(cK)?`` answered by ``andor(2,2)`` over
    ``n`` members, ``n - 2`` of them known false for ``cK`` (each query a fresh
    constant). CPU time, so that a loaded machine does not skew the growth."""
    kl = KL()
    members = ",".join(f"m{i}(x)" for i in range(1, n + 1))
    kl.tell(f"all(x)(andor(2,2){{{members}}}).")
    for k in range(queries):
        kl.tell("".join(f"~m{i}(c{k}). " for i in range(1, n - 1)))
    return timed_queries(kl, [f"m{n}(c{k})?" for k in range(queries)], time.process_time)


def avoid_cycle_us(cycles: int = 20000) -> float:
    """Microseconds for one forget-direction cycle of the paper's avoid loop: believe
    ``shouldgo(d)``, find it with ``ask_bindings(shouldgo(?x))``, disbelieve all four."""
    kl = KL()
    kl.tell("possibledirection(hardturn). possibledirection(right). "
            "possibledirection(left). possibledirection(straight).")
    dirs = [kl.parse(f"shouldgo({d})") for d in ("hardturn", "right", "left", "straight")]
    pattern = kl.parse("shouldgo(?x)")
    t0 = time.perf_counter()
    for i in range(cycles):
        kl.believe(dirs[i & 3])
        kl.ask_bindings(pattern)
        for d in dirs:
            kl.disbelieve(d)
    return (time.perf_counter() - t0) / cycles * 1e6


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--quick", action="store_true", help="skip the 10^5 size")
    args = ap.parse_args(argv)
    sizes = [1000, 10000] if args.quick else [1000, 10000, 100000]
    load, cpu, rule, chain = {}, {}, {}, {}
    for n in sizes:
        k = str(n)
        load[k], cpu[k], rule[k], chain[k] = (round(x, 4) for x in one_size(n))
    out = {
        "load_s": load,
        "load_cpu_s": cpu,
        "rule_query_ms": rule,
        "chain10_query_ms": chain,
        "growth_1e4_to_1e5": round(rule["100000"] / rule["10000"], 3) if "100000" in rule
        else None,
        "closure_1000_s": round(closure(1000, doubly=False), 4),
        "read_10k_lines_s": round(read_lines_s(), 4),
        "andor_query_ms": {str(n): round(andor_query_ms(n), 4) for n in (5, 50)},
        "avoid_cycle_us": round(avoid_cycle_us(), 2),
    }
    andor = out["andor_query_ms"]
    out["andor_growth_5_to_50"] = round(andor["50"] / andor["5"], 2)
    if not args.quick:
        out["closure_100_doubly_recursive_s"] = round(closure(100, doubly=True), 3)
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
