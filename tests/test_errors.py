"""absprob.errors.interrupted: Ctrl-C told apart from other errors, however numba wraps it."""

from __future__ import annotations

from absprob.errors import interrupted


def chained(depth: int, root: BaseException) -> BaseException:
    """``root`` wrapped in ``depth`` SystemErrors, each raised from the one below, as numba does."""
    error = root
    for _ in range(depth):
        try:
            raise SystemError("returned a result with an exception set") from error
        except SystemError as wrapped:
            error = wrapped
    return error


def test_ctrl_c_through_any_number_of_systemerrors():
    assert interrupted(KeyboardInterrupt())
    assert all(interrupted(chained(depth, KeyboardInterrupt())) for depth in (1, 2, 6))


def test_other_errors_are_not_ctrl_c():
    assert not interrupted(SystemError("plain"))
    assert not interrupted(chained(3, ValueError("a kernel's own error")))
    assert not interrupted(ValueError("x"))
    wrapped = ValueError("not numba's")
    wrapped.__cause__ = KeyboardInterrupt()
    assert not interrupted(wrapped)  # only SystemErrors are followed


def test_a_cycle_of_causes_ends():
    a, b = SystemError("a"), SystemError("b")
    a.__cause__, b.__cause__ = b, a
    assert not interrupted(a)
