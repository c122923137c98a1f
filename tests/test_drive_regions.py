"""Where each joint is (drive.results.codes_of_seated): the vectorised rule
against the rule written out joint by joint, round the loop."""

import numpy as np

from camchain.drive.results import codes_of_seated


def rule_joint_by_joint(on: np.ndarray, s: int) -> np.ndarray:
    """The rule as a reader states it: a free joint is in the span from the
    sprocket of the nearest seated joint behind it to that of the nearest
    ahead, counting round the closed loop."""
    rows, n = on.shape
    out = np.empty_like(on)
    for i in range(rows):
        seated = [j for j in range(n) if on[i, j] >= 0]
        for j in range(n):
            if not seated:
                out[i, j] = s + s * s
            elif on[i, j] >= 0:
                out[i, j] = on[i, j]
            else:
                behind = next(on[i, (j - d) % n] for d in range(1, n) if on[i, (j - d) % n] >= 0)
                ahead = next(on[i, (j + d) % n] for d in range(1, n) if on[i, (j + d) % n] >= 0)
                out[i, j] = s + s * behind + ahead
    return out


def test_a_span_wraps_round_the_end_of_the_joint_numbering():
    # Three sprockets; joints 0-1 free, 2-3 on sprocket 1, 4 free, 5 on 2, 6-7 free.
    on = np.array([[-1, -1, 1, 1, -1, 2, -1, -1]])
    s = 3

    def span(a, b):
        return s + s * a + b

    expected = [span(2, 1), span(2, 1), 1, 1, span(1, 2), 2, span(2, 1), span(2, 1)]
    assert codes_of_seated(on, s).tolist() == [expected]


def test_a_sample_with_no_joint_seated_is_all_span():
    assert codes_of_seated(np.full((2, 5), -1), 2).tolist() == [[6] * 5] * 2


def test_random_seatings_follow_the_joint_by_joint_rule():
    rng = np.random.default_rng(7)
    for s in (1, 2, 3):
        on = rng.integers(-1, s, size=(40, 17))
        on[rng.random(on.shape) < 0.6] = -1  # many free joints, some rows none seated
        on[0] = -1
        assert np.array_equal(codes_of_seated(on, s), rule_joint_by_joint(on, s))
