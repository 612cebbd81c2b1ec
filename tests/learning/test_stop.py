"""Ctrl-C during learning (learning/stop.py): the kernel's thread count, its errors, a forked
child's own thread, and a run_learning interrupted within a block of episodes, whose next call
is unchanged."""

import os

import numba
import pytest

from absprob.learning.stop import run_interruptibly

from ..interrupting import interrupted_call


def test_the_kernel_runs_with_the_given_threads_and_leaves_the_callers():
    seen = []
    before = numba.get_num_threads()
    run_interruptibly(lambda flag: seen.append((numba.get_num_threads(), int(flag[0]))), 1)
    assert seen == [(1, 0)] and numba.get_num_threads() == before


def test_an_error_of_the_kernel_is_raised_in_the_caller():
    def broken(flag):
        raise ValueError("in the kernel")

    with pytest.raises(ValueError, match="in the kernel"):
        run_interruptibly(broken, 1)


def test_ctrl_c_stops_run_learning_and_the_next_call_is_unchanged():
    """A run of minutes interrupted by a SIGALRM handler that raises KeyboardInterrupt, as
    Ctrl-C's does: run_learning raises it long before the timeout, and a short run afterwards
    (on the same kept thread, with a new flag) gives the numbers it gave before."""
    done = interrupted_call(
        "from absprob.learning import LearningConfig, run_learning\n"
        "from absprob.tasks.compiled import Task, compile_task\n"
        "task = compile_task(Task('fv2006', 'S1'))\n"
        "short = lambda: run_learning(task, None, LearningConfig(episodes=50), 2, seed=3).gains\n"
        "before = short()\n",
        "run_learning(task, None, LearningConfig(episodes=2_000_000, epsilon=1.0, horizon=10**6), 1, threads=1)",
        "print('interrupted', (short() == before).all())", timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "interrupted True"


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork on this system")
def test_a_forked_child_learns_on_a_thread_of_its_own():
    """A child forked after a run has no copy of the parent's kernel thread: it starts its own
    and gives the parent's numbers (numba's workqueue threading layer, which allows the fork)."""
    import subprocess
    import sys
    from pathlib import Path

    import absprob

    script = (
        "import os\n"
        "from absprob.learning import LearningConfig, run_learning\n"
        "from absprob.tasks.compiled import Task, compile_task\n"
        "task = compile_task(Task('fv2006', 'S1'))\n"
        "short = lambda: run_learning(task, None, LearningConfig(episodes=50), 2, seed=3, threads=1).gains\n"
        "before = short()\n"
        "pid = os.fork()\n"
        "if pid == 0:\n"
        "    os._exit(0 if (short() == before).all() else 3)\n"
        "print('child', os.waitpid(pid, 0)[1])\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                          env={"PYTHONPATH": str(Path(absprob.__file__).resolve().parents[1]), "PATH": "",
                               "NUMBA_THREADING_LAYER": "workqueue"})
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "child 0"
