import numpy as np

from absprob.learning.rng import Xoshiro, categorical, next_double, next_u64, seed_states, uniform_index


def test_xoshiro256starstar_known_output():
    # reference output of the C implementation (Blackman & Vigna) from state {1, 2, 3, 4}
    state = np.array([1, 2, 3, 4], dtype=np.uint64)
    expected = [11520, 0, 1509978240, 1215971899390074240]
    assert [int(next_u64(state)) for _ in range(4)] == expected
    py = Xoshiro(np.array([1, 2, 3, 4], dtype=np.uint64))
    assert [py.next_u64() for _ in range(4)] == expected


def test_numba_and_python_streams_agree():
    state = seed_states(123, 1)[0]
    py = Xoshiro(state.copy())
    cum = np.array([0.2, 0.5, 1.0])
    for _ in range(200):
        assert next_double(state) == py.random()
        assert uniform_index(state, 7) == py.uniform_index(7)
        assert categorical(state, cum, 0, 3) == py.categorical(cum, 0, 3)


def test_single_choices_draw_nothing():
    state = seed_states(5, 1)[0]
    before = state.copy()
    assert uniform_index(state, 1) == 0
    assert categorical(state, np.array([1.0]), 0, 1) == 0
    np.testing.assert_array_equal(state, before)


def test_seed_states_are_per_execution_and_prefix_stable():
    a, b = seed_states(7, 4), seed_states(7, 2)
    np.testing.assert_array_equal(a[:2], b)
    assert len({tuple(row) for row in a}) == 4
    assert not np.array_equal(seed_states(8, 2), b)


def test_doubles_are_uniform():
    state = seed_states(0, 1)[0]
    u = np.array([next_double(state) for _ in range(20000)])
    assert 0.0 <= u.min() and u.max() < 1.0
    assert abs(u.mean() - 0.5) < 0.01
