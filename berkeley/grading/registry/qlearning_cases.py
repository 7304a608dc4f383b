"""Exercises on Q-learning, eq. (3): the update of one transition, and epsilon-greedy choice."""

from __future__ import annotations

from typing import Any

import numpy as np

from .spec import (
    Case,
    Exercise,
    Hint,
    MalformedError,
    Outcome,
    all_close,
    as_number,
    close,
    random_cases,
    show,
)

REL, ABS = 1e-9, 1e-12
COURSE = "../notebooks/05_qlearning.ipynb"

# --- q_update -------------------------------------------------------------------------


def _update_reference(
    Q: np.ndarray, s: int, a: int, r: float, s_next: int, alpha: float, gamma: float, done: bool
) -> tuple[float, np.ndarray]:
    from berkeley.qlearning import q_update

    value = q_update(Q, s, a, r, s_next, alpha, gamma, done)
    return float(value), Q


def _update_call(func: Any, args: tuple[Any, ...]) -> tuple[Any, np.ndarray]:
    """Call the learner's update; keep the table it was given, to see it in place."""
    returned = func(*args)
    return returned, args[0]


def _update_normalise(raw: Any, case: Case) -> tuple[float, np.ndarray]:
    """(the value returned, the table after the call), their forms checked here: what
    the child sends is data, whatever the child's ``_update_call`` became."""
    shape = case.args[0].shape
    if type(raw) is not tuple or len(raw) != 2:
        raise MalformedError("the check's call sent no (value, table) pair")
    returned, Q = raw
    if type(Q) is not np.ndarray or Q.shape != shape or Q.dtype.kind not in "biuf":
        raise MalformedError(f"the table Q is no longer a {shape} array of numbers")
    if isinstance(returned, np.ndarray) and returned.shape == shape:
        raise MalformedError("returned the whole table; return the new value Q[s, a], one number")
    return as_number(returned, "the new value of Q[s, a], one number"), Q.astype(float)


def _update_agree(exp: tuple[float, np.ndarray], got: tuple[float, np.ndarray]) -> bool:
    return close(exp[0], got[0], REL, ABS) and all_close(exp[1], got[1], REL, ABS)


def _update_cases() -> list[Case]:
    Q = np.array([[0.0, 1.0], [2.0, 4.0]])
    cases = [
        Case((Q.copy(), 0, 0, 1.0, 1, 0.5, 0.5, False), "the docstring's example"),
        Case((Q.copy(), 0, 1, 1.0, 1, 0.5, 0.5, True), "the ball is touched: the episode ends"),
        Case((Q.copy(), 1, 0, 0.0, 0, 1.0, 0.9, False), "alpha = 1"),
        Case((Q.copy(), 1, 1, -1.0, 1, 0.1, 0.9, False), "a step that stays in its state"),
    ]
    return cases + _random_transitions(20010606, 16)


def _random_transitions(seed: int, n: int) -> list[Case]:
    return random_cases(seed, n, _random_transition)


def _random_transition(rng: np.random.Generator, k: int) -> Case:
    n_states, n_actions = int(rng.integers(2, 8)), 5
    table = np.round(rng.normal(0, 2, (n_states, n_actions)), 3)
    s, s_next = (int(x) for x in rng.choice(n_states, 2, replace=False))
    args = (
        table,
        s,
        int(rng.integers(n_actions)),
        float(rng.choice([0.0, 1.0, -0.1])),
        s_next,
        float(rng.uniform(0.05, 1)),
        float(rng.uniform(0.5, 0.99)),
        k % 4 == 0,
    )
    return Case(args, "a random transition, episode ends" if k % 4 == 0 else "random")


def _update_hidden() -> list[Case]:
    """Edge cases (2 points each), then another seed."""
    rng = np.random.default_rng(20010616)
    big = np.round(rng.normal(0, 3, (50, 5)), 3)
    Q = np.array([[0.5, -1.0, 2.0], [1.0, 3.0, -2.0], [0.0, 0.0, 0.0]])
    edges = [
        Case((Q.copy(), 1, 2, 1.0, 0, 0.0, 0.9, False), "alpha = 0: nothing changes", 2),
        Case((Q.copy(), 0, 1, 2.0, 1, 0.5, 0.0, False), "gamma = 0: no future", 2),
        Case((Q.copy(), 2, 0, -1.0, 2, 0.3, 0.9, True), "the last step, in its own state", 2),
        Case((big, 37, 4, 1.0, 12, 0.2, 0.95, False), "a 50 x 5 table", 2),
    ]
    return edges + _random_transitions(20010617, 10)


def _model(case: Case, *, bootstrap: str = "max next", done: bool | None = None) -> float:
    """Eq. (3) with switches for typical mistakes in the bootstrap term."""
    Q, s, a, r, s_next, alpha, gamma, is_done = case.args
    is_done = is_done if done is None else done
    future = {
        "max next": Q[s_next].max(),
        "max this": Q[s].max(),
        "same action": Q[s_next, a],
    }[bootstrap]
    target = r if is_done else r + gamma * future
    return float(Q[s, a] + alpha * (target - Q[s, a]))


def _returned(got: Outcome, value: float) -> bool:
    return got.answered and close(value, got.value[0], REL, ABS)


def _not_in_place(case: Case, exp: tuple[float, np.ndarray], got: Outcome) -> bool:
    Q, s, a = case.args[:3]
    return got.answered and _returned(got, exp[0]) and np.array_equal(got.value[1], Q)


def _others_changed(case: Case, exp: tuple[float, np.ndarray], got: Outcome) -> bool:
    Q, s, a = case.args[:3]
    changed = got.value[1] != Q
    changed[s, a] = False
    return got.answered and bool(changed.any())


UPDATE_HINTS = (
    Hint(
        "not in place",
        "the value you return is right, but Q itself did not change: write the new value "
        "into the table you were given (`Q[s, a] = ...` or `Q[s, a] += ...`), not into a "
        "copy.",
        _not_in_place,
    ),
    Hint(
        "bootstrapped past the end",
        "when `done` is True the episode has ended: no future follows, so the target is "
        "the reward alone, r, without gamma * max_b Q(s_next, b).",
        lambda case, exp, got: case.args[7] and _returned(got, _model(case, done=False)),
    ),
    Hint(
        "never bootstraps",
        "when `done` is False the target is r + gamma * max_b Q(s_next, b): you left the "
        "future out.",
        lambda case, exp, got: not case.args[7] and _returned(got, _model(case, done=True)),
    ),
    Hint(
        "max over the wrong state",
        "the max in eq. (3) is over the actions of the NEXT state, Q[s_next], not of Q[s].",
        lambda case, exp, got: _returned(got, _model(case, bootstrap="max this")),
    ),
    Hint(
        "no max",
        "eq. (3) bootstraps from the best action in s_next, max_b Q(s_next, b), not from "
        "the action just taken.",
        lambda case, exp, got: _returned(got, _model(case, bootstrap="same action")),
    ),
    Hint(
        "other entries changed",
        "only Q[s, a] may change; the other entries of the table must stay as they were.",
        _others_changed,
    ),
)


def _show_update(answer: tuple[float, np.ndarray]) -> str:
    value, Q = answer
    return f"returns {value!r}, and Q becomes {show(Q)}"


Q_UPDATE = Exercise(
    id="q_update",
    title="The Q-learning update, eq. (3)",
    signature="q_update(Q, s, a, r, s_next, alpha, gamma, done) -> float",
    params=("Q", "s", "a", "r", "s_next", "alpha", "gamma", "done"),
    notebook=COURSE,
    tolerance=f"the value and every entry of Q within {REL:g} relative",
    make_cases=_update_cases,
    reference=_update_reference,
    normalise=_update_normalise,
    agree=_update_agree,
    hints=UPDATE_HINTS,
    make_hidden=_update_hidden,
    own=(
        "berkeley.qlearning.q_update",
        "berkeley.qlearning._apply_update",
        "berkeley.grading.registry.qlearning_cases._model",
    ),
    advice="the target is r alone when done, else r plus gamma times the best Q value of "
    "s_next; move Q[s, a] a fraction alpha of the way towards it, in Q itself, and return "
    "its new value.",
    call=_update_call,
    show_answer=_show_update,
)

# --- epsilon-greedy -------------------------------------------------------------------

DRAWS = 4000  # calls per case; frequencies must lie within 5 standard errors
AGAIN = 21  # first actions of same-seeded generators, which must all be the same


def _greedy_probabilities(q_values: np.ndarray, epsilon: float) -> np.ndarray:
    """P(action): epsilon spread over all actions, the rest over the greedy ones."""
    n = q_values.size
    best = q_values == q_values.max()
    return epsilon / n + (1 - epsilon) * best / best.sum()


def _greedy_reference(q_values: np.ndarray, epsilon: float, seed: int) -> np.ndarray:
    """The probabilities, checked against the library's learner (:meth:`QLearner.act`)."""
    from berkeley.qlearning import QLearner

    learner = QLearner(1, q_values.size, epsilon=epsilon, seed=seed)
    learner.q[0] = q_values
    counts = np.bincount([learner.act(0) for _ in range(500)], minlength=q_values.size)
    p = _greedy_probabilities(q_values, epsilon)
    if not _plausible(p, counts):  # pragma: no cover - the library is tested on its own
        raise RuntimeError("the reference QLearner.act disagrees with epsilon-greedy")
    return p


def _plausible(p: np.ndarray, counts: np.ndarray) -> bool:
    n = counts.sum()
    sd = np.sqrt(n * p * (1 - p))
    return bool(np.all(np.abs(counts - n * p) <= 5 * sd + 1e-9))


def _greedy_call(func: Any, args: tuple[Any, ...]) -> dict[str, Any]:
    """Draw DRAWS actions from one seeded generator, and 21 first actions of same-seeded ones.

    The answers are compared in the checking process, once they are plain ints: an
    ``int`` subclass whose ``==`` always says True proves nothing there.
    """
    q_values, epsilon, seed = args
    rng = np.random.default_rng(seed)
    actions = [func(q_values.copy(), epsilon, rng) for _ in range(DRAWS)]
    again = [func(q_values.copy(), epsilon, np.random.default_rng(seed)) for _ in range(AGAIN)]
    return {"actions": actions, "again": again}


def _action(raw: Any, n: int) -> int:
    value = as_number(raw, f"an action index in 0..{n - 1}")
    if not (value.is_integer() and 0 <= value < n):
        raise MalformedError(f"returned {raw!r}; expected an action index in 0..{n - 1}")
    return int(value)


def _greedy_normalise(raw: Any, case: Case) -> dict[str, Any]:
    """Counts of the actions drawn, and whether they repeat, from the child's lists, whose
    lengths are checked against this process's :data:`DRAWS` and :data:`AGAIN` (the
    child's copies are the notebook's to change)."""
    n = case.args[0].size
    if type(raw) is not dict or set(raw) != {"actions", "again"}:
        raise MalformedError("the check's call sent no actions")
    for key, size in (("actions", DRAWS), ("again", AGAIN)):
        if type(raw[key]) is not list or len(raw[key]) != size:
            raise MalformedError(f"the check's call sent no {size} actions ({key})")
    actions = [_action(a, n) for a in raw["actions"]]
    again = [_action(a, n) for a in raw["again"]]
    counts = np.bincount(np.asarray(actions, dtype=int), minlength=n)
    return {"counts": counts, "repeatable": len(set(again)) == 1}


def _greedy_agree(p: np.ndarray, got: dict[str, Any]) -> bool:
    return got["repeatable"] and _plausible(p, got["counts"])


def _looks_like(case: Case, got: Outcome, p: np.ndarray) -> bool:
    return got.answered and got.value["repeatable"] and _plausible(p, got.value["counts"])


def _without_greedy(q: np.ndarray, eps: float) -> np.ndarray:
    best = q == q.max()
    p = np.where(best, (1 - eps) / best.sum(), eps / max((~best).sum(), 1))
    return p if (~best).any() else best / best.sum()


GREEDY_HINTS = (
    Hint(
        "global random",
        "draw every random number from the `rng` you are given (rng.random(), "
        "rng.integers(n)), not from `random` or `np.random`: the same seed must give the "
        "same action.",
        lambda case, exp, got: got.answered and not got.value["repeatable"],
    ),
    Hint(
        "epsilon inverted",
        "epsilon is the probability of EXPLORING (a random action); with probability "
        "1 - epsilon take the greedy action.",
        lambda case, exp, got: _looks_like(
            case, got, _greedy_probabilities(case.args[0], 1 - case.args[1])
        ),
    ),
    Hint(
        "argmin",
        "greedy means the action with the HIGHEST Q value (np.argmax).",
        lambda case, exp, got: _looks_like(
            case, got, _greedy_probabilities(-case.args[0], case.args[1])
        ),
    ),
    Hint(
        "random excludes greedy",
        "the random action is drawn from ALL actions, the greedy one included.",
        lambda case, exp, got: _looks_like(case, got, _without_greedy(*case.args[:2])),
    ),
)


def _greedy_cases() -> list[Case]:
    return [
        Case((np.array([0.0, 2.0, 1.0, -1.0, 0.5]), 0.0, 1), "epsilon = 0: always greedy"),
        Case((np.array([0.0, 2.0, 1.0, -1.0, 0.5]), 1.0, 2), "epsilon = 1: uniform"),
        Case((np.array([3.0, 1.0, 0.0, 2.0, 1.5]), 0.3, 3), "epsilon = 0.3"),
        Case((np.array([-1.0, -2.0, -0.5, -3.0, -0.7]), 0.1, 4), "negative values"),
        Case((np.array([1.0, 0.0, 4.0]), 0.5, 5), "three actions, epsilon = 0.5"),
    ]


def _greedy_hidden() -> list[Case]:
    """Other sizes and epsilons (2 points each); random Q values have no ties."""
    rng = np.random.default_rng(20010618)
    return [
        Case((np.array([0.2, -0.4]), 0.2, 11), "two actions", 2),
        Case((np.round(rng.normal(0, 1, 10), 3), 0.05, 12), "ten actions, epsilon = 0.05", 2),
        Case((np.round(rng.normal(0, 1, 4), 3), 0.9, 13), "epsilon = 0.9", 2),
        Case((np.round(rng.normal(5, 1, 6), 3), 0.25, 14), "six actions", 2),
    ]


def _describe_greedy(case: Case) -> str:
    q, eps, seed = case.args
    return (
        f"{DRAWS} calls epsilon_greedy(q_values={show(q)}, epsilon={eps!r}, rng) with "
        f"rng = np.random.default_rng({seed})"
    )


def _show_greedy(answer: Any) -> str:
    if isinstance(answer, dict):
        freq = answer["counts"] / answer["counts"].sum()
        text = f"frequencies {show(np.round(freq, 3))}"
        return text if answer["repeatable"] else text + " (and not repeatable with the same seed)"
    return f"probabilities {show(np.round(answer, 3))} (within 5 standard errors)"


EPSILON_GREEDY = Exercise(
    id="epsilon_greedy",
    title="Epsilon-greedy exploration",
    signature="epsilon_greedy(q_values, epsilon, rng) -> int",
    params=("q_values", "epsilon", "rng"),
    notebook=COURSE,
    tolerance=f"action frequencies over {DRAWS} draws within 5 standard errors",
    make_cases=_greedy_cases,
    reference=_greedy_reference,
    normalise=_greedy_normalise,
    agree=_greedy_agree,
    hints=GREEDY_HINTS,
    make_hidden=_greedy_hidden,
    own=("berkeley.qlearning.QLearner.act",),
    advice="with probability epsilon, any action uniformly at random; otherwise the action "
    "with the largest Q value; every random number from rng.",
    call=_greedy_call,
    describe=_describe_greedy,
    show_answer=_show_greedy,
    time_limit=5.0,
    optional=True,
)
