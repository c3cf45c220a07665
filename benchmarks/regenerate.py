"""Regenerate the committed results: run each benchmark script, then say what changed.

    python benchmarks/regenerate.py                   # every benchmark (over an hour; timings need a quiet machine)
    python benchmarks/regenerate.py --only vehicle    # one (repeat --only for more)
    python benchmarks/regenerate.py --cheap           # those under a minute whose targets are not timings
    python benchmarks/regenerate.py --list            # the benchmarks, their commands and files, and the cost
    python benchmarks/regenerate.py --compare OLD.json NEW.json    # the change report of two results files

Each script writes its files into results/ (or ``--out DIR``) with the commit and the command that made
them (``common.provenance``). Before a script runs, its JSON files are read; after, they are read again
and compared: every number that moved (path in the JSON, before -> after; the machine's facts and the
provenance left out, as they move with every run) and every target that changed PASS/FAIL. A script's
exit status is reported, not judged: several exit 1 when a target FAILs, which is a result.

The held-out diagnosis benchmark is not rerun here: its protocol runs it once at a frozen commit
(``diagnose_heldout.py --again WHY`` says why it ran again). Commit the code first: the results then
name a commit that holds it (a run on uncommitted changes says so in every file).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = ROOT / "results"
# keys whose values change with every run whatever the code: not reported as moved numbers
UNREPORTED_KEYS = ("provenance", "machine")


@dataclass(frozen=True)
class Benchmark:
    name: str
    script: str
    outputs: tuple  # files it writes into the results folder
    minutes: float  # about, on the 2 shared cores this was measured on
    timed: bool  # some of its targets are timings (a regeneration needs a quiet machine)
    args: tuple = ()
    protocol: str = ""  # why regenerate.py does not run it, if it does not


def _png(*stems) -> tuple:
    return tuple(f"{s}.png" for s in stems)


def _heldout_round(k: int, minutes: float, minutes_both: float) -> tuple:
    """Round k >= 2 of diagnose_heldout.py, with the library's candidates and with both sets: run once at
    that round's frozen commit, so regenerate.py never runs them."""
    stem = f"diagnosis_heldout_round{k}"
    return (
        Benchmark(
            stem,
            "diagnose_heldout.py",
            (f"{stem}.json", f"{stem}.md"),
            minutes,
            True,
            args=("--round", str(k)),
            protocol=f"held out: run once at round {k}'s frozen commit (diagnose_heldout.py --round {k} --again WHY)",
        ),
        Benchmark(
            f"{stem}_both",
            "diagnose_heldout.py",
            (f"{stem}_both.json", f"{stem}_both.md"),
            minutes_both,
            True,
            args=("--round", str(k), "--candidates", "both"),
            protocol=f"held out: run once at round {k}'s frozen commit (--round {k} --candidates both --again WHY)",
        ),
    )


BENCHMARKS = (
    Benchmark(
        "c1c2",
        "reproduce_c1c2.py",
        ("c1c2.json", "c1c2.md") + _png("c1c2_landscape", "c1c2_flat_region", "c1c2_sine_gain", "c1c2_sensitivity"),
        3,
        False,
    ),
    Benchmark("air_seat", "reproduce_002.py", ("air_seat.json", "air_seat.md", "air_seat.png"), 3, False),
    Benchmark(
        "damper_design", "damper_design.py", ("damper_design.json", "damper_design.md", "damper_design.png"), 2, True
    ),
    Benchmark("damper_dyno", "damper_dyno.py", ("damper_dyno.json", "damper_dyno.md"), 0.5, True),
    Benchmark(
        "diagnosis",
        "diagnose_blind.py",
        ("diagnosis.json", "diagnosis.md")
        + _png("diagnosis_psd", "diagnosis_regimes", "diagnosis_candidates", "diagnosis_restoring_force"),
        5,
        True,
    ),
    Benchmark(
        "diagnosis_independent",
        "diagnose_independent.py",
        ("diagnosis_independent.json", "diagnosis_independent.md", "diagnosis_independent.png"),
        15,
        True,
    ),
    Benchmark(
        "diagnosis_independent_both",
        "diagnose_independent.py",
        ("diagnosis_independent_both.json", "diagnosis_independent_both.md", "diagnosis_independent_both.png"),
        40,
        True,
        args=("--candidates", "both"),
    ),
    Benchmark(
        "diagnosis_heldout",
        "diagnose_heldout.py",
        ("diagnosis_heldout.json", "diagnosis_heldout.md"),
        15,
        True,
        protocol="held out: run once at the frozen commit (diagnose_heldout.py --again WHY to run it again)",
    ),
    Benchmark(
        "diagnosis_heldout_both",
        "diagnose_heldout.py",
        ("diagnosis_heldout_both.json", "diagnosis_heldout_both.md"),
        40,
        True,
        args=("--candidates", "both"),
        protocol="held out: run once at the frozen commit (diagnose_heldout.py --candidates both --again WHY)",
    ),
    *_heldout_round(2, minutes=15, minutes_both=40),
    *_heldout_round(3, minutes=15, minutes_both=25),
    *_heldout_round(4, minutes=5, minutes_both=20),
    *_heldout_round(5, minutes=8, minutes_both=25),
    *_heldout_round(6, minutes=15, minutes_both=30),
    Benchmark(
        "diagnosis_heldout_dev",
        "diagnose_heldout.py",
        ("diagnosis_heldout_dev.json", "diagnosis_heldout_dev.md"),
        15,
        True,
        args=("--development",),
    ),
    Benchmark(
        "friction_smoothing", "friction_smoothing.py", ("friction_smoothing.json", "friction_smoothing.md"), 0.7, False
    ),
    Benchmark(
        "mutation",
        "mutation.py",
        ("mutation.json", "mutation.md"),
        90,
        False,
        protocol="a maintainer's run of hours on a quiet machine: python benchmarks/mutation.py (see its docstring)",
    ),
    Benchmark("read_memory", "read_memory.py", ("read_memory.json", "read_memory.md"), 1, True),
    Benchmark("speed", "speed_workflows.py", ("speed.json", "speed.md", "speed_scaling.png"), 10, True),
    Benchmark("speed_air_seat", "speed_air_seat.py", ("speed_air_seat.json", "speed_air_seat.md"), 0.7, True),
    Benchmark("speed_simulator", "speed_simulator.py", ("speed_simulator.json", "speed_simulator.md"), 2, True),
    Benchmark(
        "vehicle",
        "vehicle_workflows.py",
        ("vehicle.json", "vehicle.md")
        + _png("vehicle_003_index", "vehicle_004_frf", "vehicle_004_comfort", "vehicle_000_sweep", "vehicle_000_road"),
        0.8,
        False,
    ),
)
BY_NAME = {b.name: b for b in BENCHMARKS}


def cheap(b: Benchmark) -> bool:
    """Under a minute and no timing among its targets: safe to regenerate on a shared machine."""
    return b.minutes < 1 and not b.timed and not b.protocol


def command(b: Benchmark, out: Path) -> list:
    extra = () if out.resolve() == RESULTS.resolve() else ("--out", str(out))
    return [sys.executable, str(HERE / b.script), *b.args, *extra]


# ------------------------------------------------------------------------------------------- comparing
def numbers(doc, prefix: str = "") -> dict:
    """Every number in a JSON document by its path (``cases[3].verdict.shrink_pct``), booleans and the
    per-run keys (``UNREPORTED_KEYS``) left out."""
    out = {}
    if isinstance(doc, dict):
        for k, v in doc.items():
            if k in UNREPORTED_KEYS:
                continue
            out.update(numbers(v, f"{prefix}.{k}" if prefix else str(k)))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out.update(numbers(v, f"{prefix}[{i}]"))
    elif isinstance(doc, (int, float)) and not isinstance(doc, bool):
        out[prefix] = float(doc)
    return out


def targets(doc) -> dict:
    """Every target in a document (each list under a ``checks`` key, at any depth), by its name with the
    measured figures a name may quote taken out (``named right (8/9)`` is the target ``named right (#/#)``)."""
    found = {}

    def walk(node):
        if isinstance(node, dict):
            for k, v in node.items():
                if k == "checks" and isinstance(v, list):
                    for c in v:
                        if isinstance(c, dict) and "pass" in c:
                            name = str(c.get("name", c.get("what", "")))
                            key = re.sub(r"\d[\d.,]*", "#", name)
                            while key in found:
                                key += " (again)"
                            found[key] = (name, bool(c["pass"]))
                elif k not in UNREPORTED_KEYS:
                    walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(doc)
    return found


def _same(a: float, b: float, rel: float) -> bool:
    if math.isnan(a) and math.isnan(b):
        return True
    return a == b or abs(a - b) <= rel * max(abs(a), abs(b))


def compare(before, after, rel: float = 0.0) -> dict:
    """What changed between two results documents (``before`` None: the file is new): numbers moved by
    more than ``rel`` relative, numbers only in one, targets whose verdict flipped, targets only in one."""
    if before is None:
        return {
            "new_file": True,
            "moved": [],
            "added": [],
            "removed": [],
            "flipped": [],
            "targets_added": sorted(n for n, _ in targets(after).values()),
            "targets_removed": [],
        }
    nb, na = numbers(before), numbers(after)
    tb, ta = targets(before), targets(after)
    return {
        "new_file": False,
        "moved": [(k, nb[k], na[k]) for k in nb if k in na and not _same(nb[k], na[k], rel)],
        "added": sorted(k for k in na if k not in nb),
        "removed": sorted(k for k in nb if k not in na),
        "flipped": [(ta[k][0], tb[k][1], ta[k][1]) for k in tb if k in ta and tb[k][1] != ta[k][1]],
        "targets_added": [ta[k][0] for k in ta if k not in tb],
        "targets_removed": [tb[k][0] for k in tb if k not in ta],
    }


def _verdict(passed: bool) -> str:
    return "PASS" if passed else "FAIL"


def report(name: str, change: dict, shown: int = 25) -> list:
    """Lines saying ``change`` (from ``compare``) of the file ``name``."""
    lines = [f"{name}:"]
    if change["new_file"]:
        lines.append("  new file")
    for target, old, new in change["flipped"]:
        lines.append(f"  target {_verdict(old)} -> {_verdict(new)}: {target}")
    for target in change["targets_added"]:
        lines.append(f"  target added: {target}")
    for target in change["targets_removed"]:
        lines.append(f"  target removed: {target}")
    moved = change["moved"]
    for path, old, new in moved[:shown]:
        rel = f" ({100 * (new - old) / abs(old):+.3g} %)" if old else ""
        lines.append(f"  {path}: {old:.6g} -> {new:.6g}{rel}")
    if len(moved) > shown:
        lines.append(f"  ... and {len(moved) - shown} more numbers moved")
    for what, paths in (("only before", change["removed"]), ("only after", change["added"])):
        if paths:
            more = " ..." if len(paths) > 5 else ""
            lines.append(f"  {len(paths)} number(s) {what}: {', '.join(paths[:5])}{more}")
    if len(lines) == 1:
        lines.append("  no number moved and no target changed")
    return lines


def _read_json(path: Path):
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as exc:
        raise SystemExit(f"regenerate: {path} is not readable JSON ({exc}); fix or remove it, then run again") from None


# ------------------------------------------------------------------------------------------- running
def run(b: Benchmark, out: Path, rel: float) -> tuple[int, list]:
    """Run one benchmark into ``out``; its exit status and the change report of its files."""
    jsons = [out / f for f in b.outputs if f.endswith(".json")]
    before = {p: _read_json(p) for p in jsons}
    stamps = {p: p.stat().st_mtime_ns if p.exists() else None for p in (out / f for f in b.outputs)}
    cmd = command(b, out)
    print(f"== {b.name}: {' '.join(cmd[1:])}  (about {b.minutes:g} min)", flush=True)
    t0 = time.perf_counter()
    status = subprocess.run(cmd, cwd=ROOT).returncode
    lines = [f"{b.name}: exit status {status} after {time.perf_counter() - t0:.0f} s"]
    for p in jsons:
        after = _read_json(p)
        lines += report(p.name, compare(before[p], after, rel)) if after is not None else [f"{p.name}: not written"]
    untouched = [p.name for p, t in stamps.items() if p.exists() and p.stat().st_mtime_ns == t]
    missing = [p.name for p in stamps if not p.exists()]
    if untouched:
        lines.append(f"  not rewritten by this run: {', '.join(untouched)}")
    if missing:
        lines.append(f"  missing after the run: {', '.join(missing)}")
    return status, lines


def listing() -> list:
    lines = []
    for b in BENCHMARKS:
        kind = (
            "protocol: " + b.protocol
            if b.protocol
            else "cheap (--cheap)"
            if cheap(b)
            else "timed targets: needs a quiet machine"
            if b.timed
            else "long"
        )
        lines.append(f"{b.name:28s} python benchmarks/{' '.join((b.script, *b.args))}  ~{b.minutes:g} min, {kind}")
        lines.append(f"{'':28s} -> {', '.join(b.outputs)}")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--only",
        action="append",
        choices=sorted(BY_NAME),
        metavar="NAME",
        help="run this benchmark (repeat for more); see --list",
    )
    ap.add_argument("--cheap", action="store_true", help="only those under a minute whose targets are not timings")
    ap.add_argument("--list", action="store_true", help="list the benchmarks, their commands and files; run nothing")
    ap.add_argument(
        "--compare",
        nargs=2,
        type=Path,
        metavar=("OLD.json", "NEW.json"),
        help="print the change report of two results files; run nothing",
    )
    ap.add_argument("--out", type=Path, default=RESULTS, help="the results folder (default results/)")
    ap.add_argument(
        "--rel",
        type=float,
        default=0.0,
        help="report a number as moved only beyond this relative change (default 0: any change)",
    )
    args = ap.parse_args(argv)
    if args.list:
        print("\n".join(listing()))
        return 0
    if args.compare:
        old, new = (_read_json(p) for p in args.compare)
        if new is None:
            raise SystemExit(f"regenerate: {args.compare[1]} does not exist")
        print("\n".join(report(args.compare[1].name, compare(old, new, args.rel))))
        return 0
    chosen = (
        [BY_NAME[n] for n in args.only]
        if args.only
        else [b for b in BENCHMARKS if cheap(b)]
        if args.cheap
        else [b for b in BENCHMARKS if not b.protocol]
    )
    refused = [b for b in chosen if b.protocol]
    if refused:
        raise SystemExit(f"regenerate: {refused[0].name} is not rerun here: {refused[0].protocol}")
    args.out.mkdir(parents=True, exist_ok=True)
    summary = []
    for b in chosen:
        summary += run(b, args.out, args.rel)[1]
    print("\n== what changed\n" + "\n".join(summary))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
