"""What changed between two runs of one sensitivity study, run by run: whether each run's
summary.json is the same to the bit, which figures' methods differ where not, and every verdict
that moved. It prints one line per run that differs and writes the comparison as JSON, with the
sha256 of each summary of the newer study, so that a test can check the docs' sentences against
the committed files (tests/docs/test_study_regeneration.py).

    PYTHONPATH=src python benchmarks/compare_studies.py BEFORE AFTER [--json FILE]

BEFORE and AFTER are study folders (sensitivity.json, runs/*/summary.json), e.g. a checkout of
docs/sensitivity at an older commit (``git archive REV docs/sensitivity | tar -x -C DIR``) and
docs/sensitivity.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
from pathlib import Path


def differing(a: dict, b: dict) -> list[str]:
    """The ``figure.method`` (or top-level key) entries of two summaries that differ."""
    out = []
    for key in sorted(set(a) | set(b)):
        x, y = a.get(key), b.get(key)
        if x == y:
            continue
        if isinstance(x, dict) and isinstance(y, dict) and key != "claims":
            out += [f"{key}.{m}" for m in sorted(set(x) | set(y)) if x.get(m) != y.get(m)]
        elif key != "claims":
            out.append(key)
    return out


def moved(a: dict, b: dict) -> list[dict]:
    """The claims whose verdict differs between summary ``b`` (before) and ``a`` (after)."""
    before = {(c["text"], c.get("reading")): c["verdict"] for c in b.get("claims", [])}
    return [{"claim": c["text"], "reading": c.get("reading"), "before": before[(c["text"], c.get("reading"))],
             "after": c["verdict"]}
            for c in a.get("claims", []) if before.get((c["text"], c.get("reading")), c["verdict"]) != c["verdict"]]


def compare(before: Path, after: Path) -> dict:
    runs = []
    for path in sorted(after.glob("runs/*/summary.json")):
        old = before / path.relative_to(after)
        a = json.loads(path.read_text(encoding="utf-8"))
        b = json.loads(old.read_text(encoding="utf-8")) if old.exists() else {}
        changed_claims = [c["text"] for c, d in zip(a.get("claims", []), b.get("claims", [])) if c != d]
        runs.append({"run": path.parent.name, "same": a == b, "differ": differing(a, b),
                     "claims_differ": changed_claims, "verdicts_moved": moved(a, b),
                     "sha256": hashlib.sha256(path.read_bytes()).hexdigest()})
    study = json.loads((after / "sensitivity.json").read_text(encoding="utf-8"))
    earlier = json.loads((before / "sensitivity.json").read_text(encoding="utf-8"))
    placements = [r["seconds"] for r in study["runs"] if r["kind"] == "placement"]
    return {"before_seconds": earlier["seconds"], "after_seconds": study["seconds"],
            "placement_seconds": {"median": statistics.median(placements), "min": min(placements),
                                  "max": max(placements)} if placements else None,
            "runs": runs}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    result = compare(args.before, args.after)
    for run in result["runs"]:
        if not run["same"]:
            print(f"{run['run']}: {', '.join(run['differ'])}; {len(run['claims_differ'])} claims differ"
                  + "".join(f"; {m['claim']} [{m['reading']}] {m['before']} -> {m['after']}" for m in run["verdicts_moved"]))
    same = sum(r["same"] for r in result["runs"])
    print(f"{same} of {len(result['runs'])} runs the same to the bit; {result['before_seconds']:.1f} s before, "
          f"{result['after_seconds']:.1f} s after")
    if args.json:
        args.json.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
