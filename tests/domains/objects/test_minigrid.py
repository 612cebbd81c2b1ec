"""The objects class against MiniGrid itself: the converter on MiniGrid's generators, and the
dynamics replayed step by step beside MiniGrid's own (the independent check of the model)."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.domains.objects.dynamics import LAVA, LOCKED, OPEN, Layout, step
from absprob.domains.objects.model import UNREACHED, _Atoms, _WorldView, mission_done

pytest.importorskip("minigrid")
from absprob.domains.objects.minigrid import from_minigrid, make_minigrid  # noqa: E402
from absprob.errors import ParameterError  # noqa: E402

MAPPED = ("MiniGrid-DoorKey-5x5-v0", "MiniGrid-DoorKey-8x8-v0", "MiniGrid-Unlock-v0", "MiniGrid-UnlockPickup-v0",
          "MiniGrid-BlockedUnlockPickup-v0", "MiniGrid-KeyCorridorS3R2-v0", "MiniGrid-LockedRoom-v0",
          "MiniGrid-FourRooms-v0", "MiniGrid-MultiRoom-N4-S5-v0", "MiniGrid-ObstructedMaze-1Dlhb-v0",
          "MiniGrid-LavaGapS5-v0")


def _agree(env, layout, world, where):
    cell = divmod(world.cell, layout.width)
    assert (cell[1], cell[0]) == tuple(int(v) for v in env.agent_pos), where
    assert world.direction == env.agent_dir, where
    carried = layout.carried(world)
    if env.carrying is None:
        assert carried is None, where
    else:
        assert carried is not None, where
        thing = layout.things[carried]
        assert (thing.type, thing.colour) == (env.carrying.type, env.carrying.color), where
    for k, i in enumerate(layout.doors):
        r, c = layout.things[i].cell
        door = env.grid.get(c, r)
        assert (world.doors[k] == OPEN, world.doors[k] == LOCKED) == (door.is_open, door.is_locked), where
    for i, place in enumerate(world.places):  # every thing on the grid is where MiniGrid has it
        if place >= 0:
            obj = env.grid.get(place % layout.width, place // layout.width)
            assert obj is not None and obj.type == layout.things[i].type, where


def _action(layout, goal, world, rng):
    """Half the time a uniform action, else a move towards a random thing (pickup or toggle
    when facing it): random walks alone seldom unlock a door on the larger layouts."""
    if rng.random() < 0.5:
        return int(rng.integers(6))
    view = _WorldView(layout, world, goal, _Atoms())
    pose = world.cell * 4 + world.direction
    options = [(dist, stand) for (_, _, stand), dist in zip(view.cells, view.distance) if dist[pose] < UNREACHED]
    if not options:
        return int(rng.integers(6))
    dist, stand = options[int(rng.integers(len(options)))]
    if dist[pose] == 0 and not stand:
        return int(rng.choice([3, 5, 5, 4]))
    return view._first_move(world, dist, dist[pose])


@pytest.mark.parametrize("env_id", MAPPED)
def test_replay_agrees_with_minigrid(env_id):
    """Random action sequences (half of them towards things, so that doors and keys change) from
    two seeds: the model's world and MiniGrid's agree after every step, ends included."""
    env = make_minigrid(env_id)
    changes = {"carried": 0, "doors": 0}
    for seed in (0, 7):
        layout = Layout(from_minigrid(env_id, seed))
        goal = layout.problem.goal("mission")
        rng = np.random.default_rng(seed)
        for episode in range(3):
            env.reset(seed=seed)
            world = layout.start()
            for t in range(500):
                action = _action(layout, goal, world, rng)
                _, reward, terminated, truncated, _ = env.step(action)
                before = world
                world, event = step(layout, world, action)
                changes["carried"] += layout.carried(world) != layout.carried(before)
                changes["doors"] += world.doors != before.doors
                where = f"{env_id} seed {seed} episode {episode} step {t} action {action}"
                done = event is not None or mission_done(layout, goal, world)
                assert terminated == done, where
                if event == LAVA:
                    assert reward == 0, where
                elif done:
                    assert reward > 0, where
                if event is None:
                    _agree(env, layout, world, where)
                if terminated or truncated:  # past MiniGrid's max_steps its reward goes negative
                    break
    things = {t.type for t in layout.things}
    if env_id != "MiniGrid-LockedRoom-v0":  # its key lies behind a closed door in one of six rooms
        assert changes["carried"] > 0 or things <= {"door"}, changes  # the replay exercised pickup and drop
    assert changes["doors"] > 0 or "door" not in things, changes  # and toggling doors


@pytest.mark.parametrize("env_id", MAPPED)
def test_converter_reads_several_seeds(env_id):
    for seed in (0, 1, 99):
        problem = from_minigrid(env_id, seed)
        env = make_minigrid(env_id)
        env.reset(seed=seed)
        kinds = sorted(o.type for o in env.grid.grid if o is not None and o.type in ("door", "key", "ball", "box"))
        inside = sorted(o.contains.type for o in env.grid.grid if o is not None and getattr(o, "contains", None))
        assert sorted(t.type for t in problem.things) == sorted(kinds + inside)
        assert problem.start == (int(env.agent_pos[1]), int(env.agent_pos[0]))


def test_unmapped_mission_is_refused_in_one_line():
    with pytest.raises(ParameterError, match=r"Fetch.*'(fetch|get|go get|you must fetch|pick up) a"):
        from_minigrid("MiniGrid-Fetch-5x5-N2-v0", 0)
    with pytest.raises(ParameterError, match="0..99"):
        from_minigrid("MiniGrid-DoorKey-5x5-v0", 100)
