"""What changed between two runs of one study, so that a test can check the docs' sentences
against the committed files (tests/docs/test_study_regeneration.py); the comparison is printed
and written as JSON with the sha256 of the newer files.

    PYTHONPATH=src python benchmarks/compare_studies.py BEFORE AFTER [--json FILE]

* BEFORE and AFTER study folders of the sensitivity study (sensitivity.json, runs/*/summary.json),
  e.g. a checkout of docs/sensitivity at an older commit (``git archive REV docs/sensitivity |
  tar -x -C DIR``) and docs/sensitivity: run by run, whether its summary.json is the same to the
  bit, which figures' methods differ where not, and every verdict that moved.
* BEFORE and AFTER population.json files of the population study: the maps whose numbers other
  than their run times differ (each differing value's path, LG's c_2000 mean before and after),
  and the totals (seconds, load, planning).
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


TIMES = ("seconds", "planning_seconds", "steps")  # what a run of the same cells may change: its costs


def _numbers(entry: dict) -> dict:
    return {k: v for k, v in entry.items() if k not in TIMES}


def _leaves(x: object, y: object, path: str = "") -> list[str]:
    """The paths of the values that differ between two JSON values."""
    if isinstance(x, dict) and isinstance(y, dict):
        return [p for k in sorted(set(x) | set(y)) for p in _leaves(x.get(k), y.get(k), f"{path}.{k}")]
    if isinstance(x, list) and isinstance(y, list) and len(x) == len(y):
        return [p for i, (u, v) in enumerate(zip(x, y)) for p in _leaves(u, v, f"{path}[{i}]")]
    return [] if x == y else [path]


def compare_population(before: Path, after: Path) -> dict:
    """The comparison of two population.json files (module docstring)."""
    a, b = (json.loads(p.read_text(encoding="utf-8")) for p in (after, before))
    maps = [*zip(a["buildings"], b["buildings"]), (a["reference"], b["reference"])]
    moved = [{"map": x["label"], "lg_c_2000_before": y["means"]["c_2000"].get("LG"),
              "lg_c_2000_after": x["means"]["c_2000"].get("LG"),
              "differ": sorted(k for k in set(x) | set(y) if k not in TIMES and x.get(k) != y.get(k)),
              "leaves": _leaves(_numbers(x), _numbers(y))}
             for x, y in maps if _numbers(x) != _numbers(y)]
    planning = [sum(m["planning_seconds"] for m in (*d["buildings"], d["reference"])) for d in (b, a)]
    return {"maps": len(maps), "moved": moved,
            "before": {"seconds": b["seconds"], "load": b["load"], "planning_seconds": planning[0]},
            "after": {"seconds": a["seconds"], "load": a["load"], "planning_seconds": planning[1]},
            "population_same": a["population"] == b["population"] and a["families"] == b["families"],
            "sha256": hashlib.sha256(after.read_bytes()).hexdigest()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    if args.after.is_file():
        result = compare_population(args.before, args.after)
        for m in result["moved"]:
            print(f"{m['map']}: {', '.join(m['differ'])} differ; LG c_2000 {m['lg_c_2000_before']:.4f} -> "
                  f"{m['lg_c_2000_after']:.4f}")
        print(f"{result['maps'] - len(result['moved'])} of {result['maps']} maps the same but for their run times; "
              f"population and family verdicts the same: {result['population_same']}; "
              f"{result['before']['seconds']:.1f} s before, {result['after']['seconds']:.1f} s after")
    else:
        result = compare(args.before, args.after)
        for run in result["runs"]:
            if not run["same"]:
                print(f"{run['run']}: {', '.join(run['differ'])}; {len(run['claims_differ'])} claims differ"
                      + "".join(f"; {m['claim']} [{m['reading']}] {m['before']} -> {m['after']}"
                                for m in run["verdicts_moved"]))
        same = sum(r["same"] for r in result["runs"])
        print(f"{same} of {len(result['runs'])} runs the same to the bit; {result['before_seconds']:.1f} s before, "
              f"{result['after_seconds']:.1f} s after")
    if args.json:
        args.json.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
