"""``absprob map import minigrid ID --domain objects``: every listed generator at three seeds
writes a map that loads back to the converter's map (and, where it is cheap, the same ground
model); the missions the class cannot map, and bad input, are refused in one line."""

from __future__ import annotations

import contextlib
import io

import pytest

from absprob.cli import main

pytest.importorskip("minigrid")
from absprob.domains.objects import ground_model, load_map  # noqa: E402
from absprob.domains.objects.minigrid import from_minigrid  # noqa: E402

GENERATORS = ("MiniGrid-DoorKey-5x5-v0", "MiniGrid-DoorKey-6x6-v0", "MiniGrid-DoorKey-8x8-v0", "MiniGrid-Unlock-v0",
              "MiniGrid-UnlockPickup-v0", "MiniGrid-BlockedUnlockPickup-v0", "MiniGrid-KeyCorridorS3R1-v0",
              "MiniGrid-LockedRoom-v0", "MiniGrid-MultiRoom-N2-S4-v0", "MiniGrid-FourRooms-v0",
              "MiniGrid-ObstructedMaze-1Dl-v0")
MODEL_TOO_BIG = {"MiniGrid-BlockedUnlockPickup-v0": "508,129 states, 20 s", "MiniGrid-LockedRoom-v0": "past MAX_STATES"}


def _import(tmp_path, *argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["map", "import", "minigrid", *argv, "--domain", "objects", "--out", str(tmp_path / "x.map")])
    return code, out.getvalue(), err.getvalue()


def _fields(problem):
    return problem.grid, problem.things, problem.start, problem.direction, problem.goals


@pytest.mark.parametrize("env_id", GENERATORS)
def test_every_generator_imports_and_loads_back(tmp_path, env_id):
    for seed in (0, 1, 2):
        code, out, err = _import(tmp_path, env_id, "--seed", str(seed))
        assert (code, err) == (0, "") and out.startswith(f"{tmp_path / 'x.map'}: {env_id} seed {seed} (")
        loaded, direct = load_map(tmp_path / "x.map"), from_minigrid(env_id, seed)
        assert loaded.name == f"{env_id}-seed{seed}" and _fields(loaded) == _fields(direct)
        if seed == 0 and env_id not in MODEL_TOO_BIG:  # the map is the model's whole input: one model each
            assert len(ground_model(loaded, "mission").labels) == len(ground_model(direct, "mission").labels) > 50


def test_the_report_line_by_hand(tmp_path):
    path = tmp_path / "x.map"
    assert _import(tmp_path, "MiniGrid-DoorKey-5x5-v0") == (
        0, f"{path}: MiniGrid-DoorKey-5x5-v0 seed 0 (5 x 5 grid, 1 door, 1 key, goal mission: reach a goal tile "
           "(MiniGrid's mission 'use the key to open the door and then get to the goal'))\n", "")
    code, out, _ = _import(tmp_path, "MiniGrid-MultiRoom-N2-S4-v0")
    assert out.endswith("goal mission: reach a goal tile (MiniGrid's mission 'traverse the rooms to get to the goal'); "
                        "596 unreachable cells became walls)\n")
    code, out, _ = _import(tmp_path, "MiniGrid-KeyCorridorS3R1-v0")
    assert "goal mission: carry ball1 (MiniGrid's mission 'pick up the purple ball')" in out
    assert path.read_text().startswith("; MiniGrid MiniGrid-KeyCorridorS3R1-v0 seed 0, objects class: ")


@pytest.mark.parametrize("env_id, kind, mission", [
    ("MiniGrid-GoToDoor-5x5-v0", "GoToDoorEnv", "go to the green door"),
    ("MiniGrid-Fetch-5x5-N2-v0", "FetchEnv", "go get a blue key")])
def test_missions_it_cannot_map_are_refused_in_one_line(tmp_path, env_id, kind, mission):
    assert _import(tmp_path, env_id) == (
        1, "", f"absprob map: error: {env_id}-seed0 ({kind}): its mission {mission!r} is not mapped onto an objects "
               "goal (mapped: reach the goal tile, open the door, pick up the named object; docs/domains.md)\n")
    assert not (tmp_path / "x.map").exists()


@pytest.mark.parametrize("argv, said", [
    (("MiniGrid-DoorKey-5x5-v0", "--seed", "100"), "--seed = 100 is out of range: it must lie in [0, 99]"),
    (("MiniGrid-Nope-v0",), "ENV_ID 'MiniGrid-Nope-v0' is not a registered Gymnasium id"),
    (("MiniGrid-DoorKey-5x5-v0", "--targets", "2"), "--targets and --corridors are navigation's"),
])
def test_bad_input_is_one_line(tmp_path, argv, said):
    code, out, err = _import(tmp_path, *argv)
    assert (code, out) == (1, "") and err.startswith(f"absprob map: error: {said}") and err.count("\n") == 1
