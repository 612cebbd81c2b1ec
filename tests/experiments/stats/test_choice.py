"""The pooled choice probabilities against values worked out by hand."""

import numpy as np

from absprob.experiments.stats.choice import most_chosen, pooled, quoted_episodes


def test_the_most_chosen_member_is_decided_by_the_last_episodes_and_never_pi_l():
    # 2 executions, 3 episodes, m = 2 members and π_l (last column)
    choice = np.array([[1.8, 0.1, 0.1],   # member 0 leads early only
                       [0.2, 0.6, 1.2],
                       [0.2, 0.7, 1.1]])  # π_l leads late, but it is not a member
    assert most_chosen(choice, last=2) == 1
    assert most_chosen(choice, last=3) == 0
    assert most_chosen(np.array([[1.0, 1.0, 0.0]]), last=1) == 0  # the first of equals


def test_pooled_curves_weigh_each_execution_the_same():
    # cell a: 2 executions, m = 1; cell b: 1 execution, m = 2 (another ordering's library)
    a = np.array([[1.0, 1.0], [1.5, 0.5]])
    b = np.array([[0.2, 0.3, 0.5], [0.1, 0.6, 0.3]])
    curves = pooled([(2, a), (1, b)], last=1)
    # b's most chosen member over its last episode: member 1 (0.6)
    np.testing.assert_allclose(curves.own, [(1.0 + 0.5) / 3, (0.5 + 0.3) / 3])
    np.testing.assert_allclose(curves.top, [(1.0 + 0.3) / 3, (1.5 + 0.6) / 3])
    np.testing.assert_allclose(curves.others, [0.2 / 3, 0.1 / 3])
    np.testing.assert_allclose(curves.own + curves.top + curves.others, 1.0)
    assert np.isclose(curves.uniform, (2 / 2 + 1 / 3) / 3) and np.isclose(curves.options, (2 * 2 + 3) / 3)
    assert (curves.cells, curves.executions) == (2, 3)
    assert curves.at(2) == {"own": curves.own[1], "most_chosen": curves.top[1], "others": curves.others[1]}


def test_quoted_episodes_are_those_up_to_k_and_k():
    assert quoted_episodes(2000) == (10, 100, 1000, 2000)
    assert quoted_episodes(1000) == (10, 100, 1000)
    assert quoted_episodes(40) == (10, 40)
    assert quoted_episodes(5) == (5,)
