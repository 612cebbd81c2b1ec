"""What changed between two runs of the population study (population.json): the maps whose
numbers other than their run times differ, with LG's c_2000 mean before and after, and the
totals (seconds, load, planning). Writes JSON with the newer file's sha256, so that a test can
check the docs' sentences against the committed study (tests/docs/test_study_regeneration.py).

    PYTHONPATH=src python benchmarks/compare_population.py BEFORE.json AFTER.json [--json FILE]
"""

from __future__ import annotations

import argparse
import hashlib
import json
from pathlib import Path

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


def compare(before: Path, after: Path) -> dict:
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
    result = compare(args.before, args.after)
    for m in result["moved"]:
        print(f"{m['map']}: {', '.join(m['differ'])} differ; LG c_2000 {m['lg_c_2000_before']:.4f} -> "
              f"{m['lg_c_2000_after']:.4f}")
    print(f"{result['maps'] - len(result['moved'])} of {result['maps']} maps the same but for their run times; "
          f"population and family verdicts the same: {result['population_same']}; "
          f"{result['before']['seconds']:.1f} s before, {result['after']['seconds']:.1f} s after")
    if args.json:
        args.json.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
