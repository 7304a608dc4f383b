"""The checks: the solutions pass, typical mistakes get their hint, and learner code that
raises, hangs or mutates its inputs is reported, never a crash.

(What a hostile function cannot do, and the hidden cases, are in test_grading_isolation.py.)
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import multiprocessing
import time

import cv2
import numpy as np
import pytest
from paths import SOURCE_DIR
from scipy import stats

import berkeley
from berkeley.cameras import make_camera
from berkeley.chimerge import chimerge as library_chimerge
from berkeley.config import GREEN, RED, WHITE
from berkeley.grading import EXERCISES, Report, check, grade
from berkeley.grading.generate import solution_functions
from berkeley.grading.registry.chimerge_cases import chi2_model, chimerge_model
from berkeley.scenario import scenario

IDS = (
    "blob_features",
    "discounted_stimulus",
    "stimulus_class",
    "pearson_r",
    "variation",
    "selection_rule",
    "pair_chi2",
    "chimerge",
    "interval_state",
    "q_update",
    "epsilon_greedy",
)

# The solutions of exercises/source/ (the library's own functions are switched off
# while a check runs: each exercise's solution is written without them).
SOLUTIONS = solution_functions(SOURCE_DIR)


def test_registry_holds_the_fixed_ids() -> None:
    assert tuple(EXERCISES) == IDS
    for exercise_id, ex in EXERCISES.items():
        assert ex.id == exercise_id and ex.tolerance and ex.cases
        assert ex.notebook.startswith("../notebooks/0")


def test_the_exercises_follow_the_course() -> None:
    """Numbered in the order they are taught: each after (or with) the one before."""
    taught = [ex.notebook.split("/")[-1][:2] for ex in EXERCISES.values()]
    assert taught == sorted(taught) and taught[0] == "02"  # blob features, notebook 02


@pytest.mark.parametrize("exercise_id", IDS)
def test_the_solution_passes_and_the_verdict_says_so(exercise_id, capsys) -> None:
    report = check(exercise_id, SOLUTIONS[exercise_id])
    assert isinstance(report, Report) and report.passed and bool(report)
    text = repr(report)
    assert text.startswith(f"✔ {EXERCISES[exercise_id].name}: all ")
    assert EXERCISES[exercise_id].tolerance in text and str(report) == text
    assert "✔" in report._repr_html_() and "#2e7d32" in report._repr_html_()
    assert capsys.readouterr().out == ""  # the verdict is the display, never printed


def test_a_failing_verdict_is_false_and_shows_in_red(capsys) -> None:
    report = check("stimulus_class", lambda s: 1)
    assert not report and report.passed is False
    assert repr(report).startswith("✘ stimulus_class does not match the reference")
    html = report._repr_html_()
    assert "#c62828" in html and "&#x27;stimulus_class&#x27;" in html  # escaped
    assert capsys.readouterr().out == ""


# --- equivalent forms are accepted ----------------------------------------------------


def test_lists_ints_and_numpy_scalars_are_accepted() -> None:
    assert grade(
        EXERCISES["discounted_stimulus"], lambda n, g=0.9: [g ** (n - 1 - i) for i in range(n)]
    ).passed
    assert grade(
        EXERCISES["stimulus_class"], lambda s: float(min(math.floor(10 * s), 9) + 1)
    ).passed
    assert grade(
        EXERCISES["stimulus_class"], lambda s: np.int64(min(math.floor(10 * s), 9) + 1)
    ).passed
    assert grade(EXERCISES["pearson_r"], lambda x, y: np.array(stats.pearsonr(x, y)[0])).passed
    chimerge, blob_features = SOLUTIONS["chimerge"], SOLUTIONS["blob_features"]
    assert grade(EXERCISES["chimerge"], lambda v, y, t: tuple(chimerge(v, y, t))).passed
    assert grade(EXERCISES["chimerge"], lambda v, y, t: np.array(chimerge(v, y, t))).passed
    assert grade(EXERCISES["blob_features"], lambda im: list(blob_features(im))).passed
    assert grade(EXERCISES["blob_features"], lambda im: tuple(blob_features(im))).passed


def test_pair_chi2_cases_without_empty_classes_agree_with_scipy() -> None:
    """An independent fact behind the expected values: scipy's chi2 of the 2 x k table."""
    n = 0
    for case in EXERCISES["pair_chi2"].cases:
        table = np.array(case.args)
        if (table.sum(axis=0) > 0).all():
            expected = stats.chi2_contingency(table, correction=False)[0]
            assert berkeley.pair_chi2(*case.args) == pytest.approx(expected, rel=1e-9)
            n += 1
    assert n >= 5


def test_chimerge_cases_agree_with_the_exact_model() -> None:
    """The exact (Fraction) ChiMerge used to vet cases equals the library on all of them."""
    for case in EXERCISES["chimerge"].cases:
        groups = chimerge_model(*case.args)
        assert [g[0] for g in groups] == library_chimerge(*case.args).bounds.tolist()


# --- typical mistakes, written as a learner would ------------------------------------


def _stim_reversed(length, gamma=0.9):
    return np.array([gamma**i for i in range(length)])


def _stim_off_by_one(length, gamma=0.9):
    return np.array([gamma ** (length - i) for i in range(length)])


def _stim_no_default(length, gamma):
    return gamma ** np.arange(length - 1, -1, -1.0)


def _stim_too_long(length, gamma=0.9):
    return gamma ** np.arange(length, -1, -1.0)


def _class_eleven(s):
    return int(s * 10) + 1


def _class_rounded(s):
    return min(round(s * 10), 9) + 1


def _class_zero_based(s):
    return min(int(s * 10), 9)


def _r_covariance(x, y):
    return float(np.mean((x - x.mean()) * (y - y.mean())))


def _r_sample_covariance(x, y):
    return float(np.cov(x, y)[0, 1])


def _r_abs(x, y):
    return abs(float(np.corrcoef(x, y)[0, 1]))


def _r_squared(x, y):
    return float(np.corrcoef(x, y)[0, 1]) ** 2


def _r_no_sqrt(x, y):
    dx, dy = x - x.mean(), y - y.mean()
    return float(np.sum(dx * dy) / (np.sum(dx * dx) * np.sum(dy * dy)))


def _r_not_centred(x, y):
    return float(np.sum(x * y) / np.sqrt(np.sum(x * x) * np.sum(y * y)))


def _r_mixed_ddof(x, y):
    return float(np.cov(x, y)[0, 1] / (x.std() * y.std()))


def _var_parts(f, series):
    f, series = np.asarray(f, float), np.asarray(series)
    return [f[series == k] for k in np.unique(series)]


def _var_pooled(f, series, scale, ddof=0, power=0.5):
    parts = _var_parts(f, series)
    squares = sum(float(np.sum((p - p.mean()) ** 2)) for p in parts)
    return (squares / (len(f) - ddof)) ** power / scale


def _var_overall(f, series, scale):
    return float(np.std(f)) / scale


def _var_unpooled(f, series, scale):
    return float(np.mean([p.std() for p in _var_parts(f, series)])) / scale


def _var_no_scale(f, series, scale):
    return _var_pooled(f, series, 1.0)


def _var_sorted_ids(f, series, scale):
    """Takes a new series wherever the id changes: right only when the ids are grouped."""
    f, series = np.asarray(f, float), np.asarray(series)
    cuts = np.flatnonzero(np.diff(series)) + 1
    parts = np.split(f, cuts)
    return (sum(float(np.sum((p - p.mean()) ** 2)) for p in parts) / len(f)) ** 0.5 / scale


def _state(value, bounds, prepend="above 0", side="right", first=0):
    from bisect import bisect_left, bisect_right

    bounds = list(bounds)
    if prepend == "always" or (prepend == "above 0" and bounds[0] > 0):
        bounds = [0.0, *bounds]
    find = bisect_right if side == "right" else bisect_left
    return max(find(bounds, value) - 1, 0) + first


def _chi2_loops(a, b, expected=lambda r, c, n: r * c / n, zero="divide"):
    total = 0.0
    rows = [[int(v) for v in a], [int(v) for v in b]]  # Python ints: 0 / 0 raises
    n = sum(map(sum, rows))
    for row in rows:
        for j in range(len(row)):
            e = expected(sum(row), rows[0][j] + rows[1][j], n)
            if e == 0 and zero == "kerber":
                e = 0.1
            total += (row[j] - e) ** 2 / e
    return total


def _chi2_numpy_nan(a, b):
    A = np.array([a, b], dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        E = np.outer(A.sum(1), A.sum(0)) / A.sum()
        return float(np.sum((A - E) ** 2 / E))


def _chi2_zero_division(a, b):
    return _chi2_loops(a, b)


def _chi2_kerber(a, b):
    return _chi2_loops(a, b, zero="kerber")


def _chi2_floored(a, b):
    def floored(r, c, n):
        return r * c // n

    total, rows = 0.0, [list(a), list(b)]
    n = sum(map(sum, rows))
    for row in rows:
        for j in range(len(row)):
            e = floored(sum(row), rows[0][j] + rows[1][j], n)
            if e > 0:
                total += (row[j] - e) ** 2 / e
    return total


def _chi2_one_row(a, b):
    A = np.array([a, b], dtype=float)
    keep = A.sum(0) > 0
    E = np.outer(A.sum(1), A.sum(0)) / A.sum()
    return float(np.sum((A[0, keep] - E[0, keep]) ** 2 / E[0, keep]))


def _rows(values, labels):
    distinct = sorted(set(values.tolist()))
    classes = sorted(set(labels.tolist()))
    rows = [[int(np.sum((values == v) & (labels == c))) for c in classes] for v in distinct]
    return distinct, rows


def _chimerge(values, labels, threshold, *, chi2=berkeley.pair_chi2, at_equality=False,
              all_ties=False, sweep=False, rightmost=False, bounds="lower"):  # fmt: skip
    """A plain ChiMerge with the switches a learner gets wrong."""
    groups, rows = _rows(values, labels)
    groups = [[g] for g in groups]
    while len(rows) > 1:
        chi = [chi2(rows[i], rows[i + 1]) for i in range(len(rows) - 1)]
        low = min(chi)
        if low > threshold or (low == threshold and not at_equality):
            break
        if sweep:
            chosen = [i for i, x in enumerate(chi) if x < threshold]
        elif all_ties:
            chosen = [i for i, x in enumerate(chi) if x == low]
        else:
            tied = [i for i, x in enumerate(chi) if x == low]
            chosen = [tied[-1] if rightmost else tied[0]]
        for i in reversed(chosen):
            rows[i : i + 2] = [[x + y for x, y in zip(rows[i], rows[i + 1], strict=True)]]
            groups[i : i + 2] = [groups[i] + groups[i + 1]]
    if bounds == "upper":
        return [g[-1] for g in groups]
    if bounds == "cuts":
        return [g[0] for g in groups[1:]]
    return [g[0] for g in groups]


def _chimerge_per_example(values, labels, threshold):
    order = np.argsort(values, kind="stable")
    v, y = values[order], labels[order]
    classes = sorted(set(y.tolist()))
    rows = [[int(label == c) for c in classes] for label in y]
    bounds = list(v)
    while len(rows) > 1:
        chi = [berkeley.pair_chi2(rows[i], rows[i + 1]) for i in range(len(rows) - 1)]
        i = int(np.argmin(chi))
        if chi[i] >= threshold:
            break
        rows[i : i + 2] = [[a + b for a, b in zip(rows[i], rows[i + 1], strict=True)]]
        del bounds[i + 1]
    return bounds


def _q_past_end(Q, s, a, r, s_next, alpha, gamma, done):
    Q[s, a] += alpha * (r + gamma * Q[s_next].max() - Q[s, a])
    return Q[s, a]


def _q_wrong_state(Q, s, a, r, s_next, alpha, gamma, done):
    target = r if done else r + gamma * Q[s].max()
    Q[s, a] += alpha * (target - Q[s, a])
    return Q[s, a]


def _q_not_in_place(Q, s, a, r, s_next, alpha, gamma, done):
    Q = Q.copy()
    target = r if done else r + gamma * Q[s_next].max()
    Q[s, a] += alpha * (target - Q[s, a])
    return Q[s, a]


def _q_returns_without_writing(Q, s, a, r, s_next, alpha, gamma, done):
    target = r if done else r + gamma * Q[s_next].max()
    return Q[s, a] + alpha * (target - Q[s, a])


def _q_sarsa_like(Q, s, a, r, s_next, alpha, gamma, done):
    target = r if done else r + gamma * Q[s_next, a]
    Q[s, a] += alpha * (target - Q[s, a])
    return Q[s, a]


def _q_never_bootstraps(Q, s, a, r, s_next, alpha, gamma, done):
    Q[s, a] += alpha * (r - Q[s, a])
    return Q[s, a]


def _q_whole_row(Q, s, a, r, s_next, alpha, gamma, done):
    target = r if done else r + gamma * Q[s_next].max()
    Q[s] += alpha * (target - Q[s, a])
    return Q[s, a]


def _eg_global(q, eps, rng):
    explore = np.random.random() < eps  # noqa: NPY002 - the mistake under test
    return int(np.random.randint(len(q))) if explore else int(np.argmax(q))  # noqa: NPY002


def _eg_inverted(q, eps, rng):
    return int(np.argmax(q)) if rng.random() < eps else int(rng.integers(len(q)))


def _eg_argmin(q, eps, rng):
    return int(rng.integers(len(q))) if rng.random() < eps else int(np.argmin(q))


def _eg_excludes_greedy(q, eps, rng):
    best = int(np.argmax(q))
    if rng.random() < eps:
        return int(rng.choice([a for a in range(len(q)) if a != best]))
    return best


def _blobs(image, *, colours=(RED, GREEN, WHITE), swap=False, scale=1, offset=0, absent=None):
    h, w = image.shape[:2]
    out = []
    for colour in colours:
        ys, xs = np.nonzero(np.all(image == colour, axis=-1))
        if xs.size == 0:
            out += list(absent or ((w - 1) / 2, (h - 1) / 2)) + [0]
            continue
        x, y = xs.mean() + offset, ys.mean() + offset
        out += [y, x] if swap else [x, y]
        out.append(xs.size * scale)
    return out


def _blob_moments_255(image):
    out = []
    for colour in (RED, GREEN, WHITE):
        m = cv2.moments(cv2.inRange(image, colour, colour))
        out += [m["m10"] / m["m00"], m["m01"] / m["m00"], m["m00"]] if m["m00"] else [0, 0, 0]
    return out


MISTAKES = [
    ("discounted_stimulus", _stim_reversed, "reversed"),
    ("discounted_stimulus", _stim_off_by_one, "off by one"),
    ("discounted_stimulus", _stim_no_default, "default gamma"),
    ("discounted_stimulus", _stim_too_long, "length"),
    ("stimulus_class", _class_eleven, "class 10 misses 1.0"),
    ("stimulus_class", _class_rounded, "rounded"),
    ("stimulus_class", _class_zero_based, "zero-based"),
    ("pearson_r", _r_covariance, "covariance"),
    ("pearson_r", _r_sample_covariance, "covariance"),
    ("pearson_r", _r_abs, "abs"),
    ("pearson_r", _r_squared, "squared"),
    ("pearson_r", _r_no_sqrt, "no square root"),
    ("pearson_r", _r_not_centred, "not centred"),
    ("pearson_r", _r_mixed_ddof, "mixed ddof"),
    ("pair_chi2", _chi2_numpy_nan, "summed over empty classes"),
    ("pair_chi2", _chi2_zero_division, "summed over empty classes"),
    ("pair_chi2", _chi2_kerber, "summed over empty classes"),
    ("pair_chi2", _chi2_floored, "floored expected counts"),
    ("pair_chi2", _chi2_one_row, "one interval only"),
    ("chimerge", lambda v, y, t: _chimerge(v, y, t, at_equality=True), "merged at equality"),
    (
        "chimerge",
        lambda v, y, t: _chimerge(v, y, t, all_ties=True),
        "merged all tied pairs at once",
    ),
    ("chimerge", lambda v, y, t: _chimerge(v, y, t, sweep=True), "merged in one sweep"),
    ("chimerge", lambda v, y, t: _chimerge(v, y, t, rightmost=True), "rightmost tie"),
    ("chimerge", lambda v, y, t: _chimerge(v, y, t, bounds="upper"), "upper bounds"),
    ("chimerge", lambda v, y, t: _chimerge(v, y, t, bounds="cuts"), "cut points only"),
    (
        "chimerge",
        lambda v, y, t: _chimerge(v, y, t, chi2=_chi2_kerber),
        "summed over empty classes",
    ),
    ("interval_state", lambda v, b: _state(v, b, prepend="never"), "no own state"),
    ("interval_state", lambda v, b: _state(v, b, prepend="always"), "always its own state"),
    ("interval_state", lambda v, b: _state(v, b, side="left"), "closed at the top"),
    ("interval_state", lambda v, b: _state(v, b, first=1), "counted from 1"),
    ("q_update", _q_past_end, "bootstrapped past the end"),
    ("q_update", _q_wrong_state, "max over the wrong state"),
    ("q_update", _q_not_in_place, "not in place"),
    ("q_update", _q_returns_without_writing, "not in place"),
    ("q_update", _q_sarsa_like, "no max"),
    ("q_update", _q_never_bootstraps, "never bootstraps"),
    ("q_update", _q_whole_row, "other entries changed"),
    ("epsilon_greedy", _eg_global, "global random"),
    ("epsilon_greedy", _eg_inverted, "epsilon inverted"),
    ("epsilon_greedy", _eg_argmin, "argmin"),
    ("epsilon_greedy", _eg_excludes_greedy, "random excludes greedy"),
    ("variation", _var_overall, "overall"),
    ("variation", lambda f, s, c: _var_pooled(f, s, c, power=1.0), "variance"),
    ("variation", _var_no_scale, "scale"),
    ("variation", lambda f, s, c: _var_pooled(f, s, c * c), "scale"),
    ("variation", _var_unpooled, "not pooled"),
    ("variation", lambda f, s, c: _var_pooled(f, s, c, ddof=1), "ddof"),
    ("blob_features", lambda im: _blobs(im, swap=True), "swapped x and y"),
    (
        "blob_features",
        lambda im: _blobs(im, colours=((255, 0, 0), GREEN, WHITE)),
        "RGB instead of BGR",
    ),
    ("blob_features", lambda im: _blobs(im, scale=255), "area times 255"),
    ("blob_features", lambda im: _blobs(im, offset=1), "one-based"),
    ("blob_features", lambda im: _blobs(im, absent=(0, 0)), "absent colour"),
    ("blob_features", _blob_moments_255, "area times 255"),
    ("blob_features", lambda im: np.roll(_blobs(im), 3), "order"),
]


@pytest.mark.parametrize(
    ("exercise_id", "func", "hint"), MISTAKES, ids=[f"{m[0]}-{m[2]}" for m in MISTAKES]
)
def test_a_typical_mistake_fails_with_its_hint(exercise_id, func, hint) -> None:
    report = grade(EXERCISES[exercise_id], func)
    assert not report.passed
    assert report.hint_id == hint, report.text()
    text = report.text()
    assert "hint: " + report.failure.hint.message in text
    assert "input:" in text and "expected:" in text


def test_blob_cases_include_frames_of_the_course_camera() -> None:
    """Visible and hidden cases hold the course world's 48 x 36 frames (as its camera
    draws them), with the ball seen and not; on every case the expected f1..f9 equal an
    independent exact-colour count (``_blobs``), so the colour cube reads them exactly."""
    ex = EXERCISES["blob_features"]
    config = scenario("claims-174").world  # the course world, by its stored name
    assert (config.camera.width_px, config.camera.height_px) == (48, 36)
    camera = make_camera(config)
    for cases, at_least in ((ex.cases, 5), (ex.hidden_cases, 4)):
        frames = [c for c in cases if c.label.startswith("the course camera")]
        assert len(frames) >= at_least, [c.label for c in cases]
        assert {c.args[0].shape for c in frames} == {(36, 48, 3)}
        areas = [ex.reference(*c.args)[2] for c in frames]
        assert min(areas) == 0 and max(areas) > 0  # the ball out of view, and in it
    for case in ex.cases + ex.hidden_cases:
        expected, counted = ex.reference(*case.args), _blobs(case.args[0])
        np.testing.assert_allclose(expected, counted, atol=1e-9, err_msg=case.label)
    behind = next(c for c in ex.cases if c.label == "the course camera: the ball behind")
    np.testing.assert_array_equal(behind.args[0], camera.render((1.2, 1.68, 0.0), (0.6, 1.68)))
    assert ex.reference(*behind.args)[:3].tolist() == [23.5, 17.5, 0.0]  # absent: the centre


def test_variation_cases_by_hand() -> None:
    """sqrt((2 + 8) / 5) / 10 by hand; constant series move 0, however far apart they lie."""
    ex = EXERCISES["variation"]
    assert ex.expected(1) == pytest.approx(math.sqrt(2) / 10, rel=1e-12)
    feature, series, scale = ex.cases[3].args
    assert ex.expected(4) == 0.0 and np.std(feature) / scale > 0.5


def test_the_hidden_variation_cases_catch_ids_taken_as_grouped() -> None:
    ex = EXERCISES["variation"]
    assert grade(ex, _var_sorted_ids).passed  # the visible cases have their ids grouped
    hidden = dataclasses.replace(ex, make_cases=lambda: ex.hidden_cases, _cache={})
    report = grade(hidden, _var_sorted_ids)
    assert not report.passed
    assert report.failure.case.label == "the steps of the series interleaved"


def test_interval_state_cases_by_hand() -> None:
    """Bounds from 4 get a bound at 0 first ("no ball"); Table 4's, from 0, do not."""
    ex = EXERCISES["interval_state"]
    by_hand = [0, 0, 2, 1, 3, 4, 0, 0, 1, 4, 13, 13]  # f3 = 0, 2, 12.5, 4, 25, 500; Table 4
    assert [ex.expected(n) for n in range(1, 13)] == by_hand


def test_one_interval_per_example_is_caught() -> None:
    """(on the small cases only: this learner is far too slow for Table 4's 2,381)"""
    full = EXERCISES["chimerge"]
    small = [c for c in full.cases if c.args[0].size < 100]
    exercise = dataclasses.replace(full, make_cases=lambda: small, _cache={})
    assert grade(exercise, _chimerge_per_example).hint_id == "not distinct"


def test_a_wrong_answer_shows_input_expected_and_got() -> None:
    text = grade(EXERCISES["discounted_stimulus"], _stim_reversed).text()
    assert text.startswith(
        "✘ discounted_stimulus does not match the reference on case 2 of 15, the default gamma:"
    )
    assert "input:    discounted_stimulus(length=4)" in text
    assert "expected: array([0.729, 0.81 , 0.9  , 1.   ])" in text
    assert "got:      array([1.   , 0.9  , 0.81 , 0.729])" in text


def test_feedback_never_shows_the_reference_code() -> None:
    source = inspect.getsource(library_chimerge)
    lines = {line.strip() for line in source.splitlines() if len(line.strip()) > 25}
    for exercise_id, func, _ in MISTAKES:
        if exercise_id == "chimerge":
            text = grade(EXERCISES[exercise_id], func).text()
            assert not [line for line in lines if line in text]


# --- code that raises, hangs, returns junk or mutates its inputs ---------------------


def test_an_exception_is_reported_with_its_type_message_line_and_case() -> None:
    def pearson_r(x, y):
        n = len(x)
        return n / (n - n)

    report = check("pearson_r", pearson_r)
    assert not report
    out = report.text()
    assert "✘ pearson_r raised an exception on case 1 of" in out
    assert "ZeroDivisionError: division by zero" in out
    assert "return n / (n - n)" in out
    assert "input:    pearson_r(x=array([1., 2., 3.]), y=array([2., 4., 6.]))" in out


def test_not_implemented_says_to_write_the_function() -> None:
    def chimerge(values, labels, threshold):
        raise NotImplementedError("write your solution here")

    text = grade(EXERCISES["chimerge"], chimerge).text()
    assert "is not written yet" in text


def test_an_endless_loop_fails_within_the_time_limit_and_is_stopped() -> None:
    exercise = dataclasses.replace(EXERCISES["stimulus_class"], time_limit=0.3, _cache={})

    def stimulus_class(s):
        k = 0
        while k < 10:  # forgot k += 1
            pass
        return k

    start = time.monotonic()
    report = grade(exercise, stimulus_class)
    elapsed = time.monotonic() - start
    assert not report.passed and report.failure.outcome.timed_out
    assert "did not return within 0.3 s on case 1 of 40; the check stopped it." in report.text()
    assert elapsed < 20  # a guard against a hang, not a timing requirement
    children = multiprocessing.active_children()
    assert not [p for p in children if p.name == "berkeley-grading-child"]


def test_an_answer_of_the_wrong_form_is_explained() -> None:
    text = grade(EXERCISES["pearson_r"], lambda x, y: np.corrcoef(x, y)).text()
    assert "gave an answer of the wrong form" in text and "shape (2, 2)" in text
    text = grade(EXERCISES["q_update"], lambda Q, *rest: Q).text()
    assert "return the new value Q[s, a], one number" in text


def test_a_function_that_scribbles_on_its_inputs_passes_and_leaves_the_cases_intact() -> None:
    exercise = EXERCISES["chimerge"]
    before = [
        tuple(np.copy(a) if isinstance(a, np.ndarray) else a for a in c.args)
        for c in exercise.cases
    ]
    chimerge = SOLUTIONS["chimerge"]

    def vandal(values, labels, threshold):
        assert not np.all(values == -1.0)  # each call has its own copy of the inputs
        answer = chimerge(values.copy(), labels.copy(), threshold)
        values[:] = -1.0  # a learner who sorts or scribbles in place
        labels[:] = 0
        return answer

    assert grade(exercise, vandal).passed
    for case, old in zip(exercise.cases, before, strict=True):
        for a, b in zip(case.args, old, strict=True):
            assert np.array_equal(a, b)


def test_q_update_changes_only_the_table_it_is_given() -> None:
    exercise = EXERCISES["q_update"]
    tables = [np.copy(c.args[0]) for c in exercise.cases]
    assert grade(exercise, SOLUTIONS["q_update"]).passed
    for case, table in zip(exercise.cases, tables, strict=True):
        assert np.array_equal(case.args[0], table)


def test_unknown_ids_and_non_callables_are_errors() -> None:
    with pytest.raises(ValueError, match="exercise_id must be one of"):
        check("pearson", berkeley.pearson_r)
    with pytest.raises(TypeError, match="func must be the function you wrote"):
        check("pearson_r", 3.0)
    with pytest.raises(ValueError, match="number must be in 1.."):
        EXERCISES["pearson_r"].inputs(0)


def test_chi2_model_reproduces_table4_first_pair() -> None:
    """The paper's 73.1 with empty classes skipped, Kerber's 0.1 gives 73.3."""
    first = [40, 13, 11, 4, 10, 0, 3, 2, 0, 2]
    second = [281, 81, 12, 8, 2, 2, 4, 0, 0, 3]
    assert round(chi2_model(first, second), 1) == 73.1
    assert round(chi2_model(first, second, empty="kerber"), 1) == 73.3


def test_a_hint_that_fits_by_coincidence_is_not_shown() -> None:
    """A constant answer is right or 'zero-based' on a few cases; no hint claims it."""
    report = grade(EXERCISES["stimulus_class"], lambda s: 1)
    assert report.hint_id is None
    assert "hint: " + EXERCISES["stimulus_class"].advice in report.text()
