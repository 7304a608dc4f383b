"""ChiMerge, eq. (2): against the paper's Table 4, scipy, and the exact plain reference.

The reference (``berkeley/_chimerge_reference.py``) is checked against hand-computed
cases and scipy here too; the fast engine is then checked against it, merge by merge,
with its compiled loop and without (the compiled loop's tests fail where a C compiler
could have built it and skip only where none is). The transformer ``ChiMerge`` runs
scikit-learn's own estimator checks.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from fractions import Fraction

import numpy as np
import pytest
import scipy.stats
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from kernels import require_kernel
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.linear_model import LogisticRegression
from sklearn.model_selection import GridSearchCV
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import OneHotEncoder
from sklearn.utils.estimator_checks import parametrize_with_checks

from berkeley import _chimerge_engine as engine
from berkeley._chimerge_reference import chi2_exact, count_rows, reference_chimerge
from berkeley.chimerge import ChiMerge, chimerge, pair_chi2
from berkeley.paper import CHI2_THRESHOLD, SIGNIFICANCE, TABLE4, table4_examples


def require_the_compiled_loop():
    """Skip only where the kernel cannot be built; where it can, a missing one fails."""
    require_kernel(engine.kernel, "ChiMerge's compiled loop")


@contextmanager
def engine_loop(compiled):
    """Run the engine with its compiled loop (see require_the_compiled_loop) or without."""
    saved = engine.kernel
    if compiled:
        require_the_compiled_loop()
    engine.kernel = saved if compiled else None
    try:
        yield
    finally:
        engine.kernel = saved


both_loops = pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])


def assert_matches_reference(values, labels, threshold, **options):
    """The library's result equals the reference's: bounds, counts, every chi2 (as the
    nearest float) and every merge, in order."""
    result = chimerge(values, labels, threshold, **options)
    expected = reference_chimerge(values, labels, threshold, **options)
    np.testing.assert_array_equal(result.bounds, expected.bounds)
    np.testing.assert_array_equal(result.counts, expected.counts)
    assert result.chi2.tolist() == [float(c) for c in expected.chi2]  # nearest float, exactly
    got = [(m.left_bound, m.right_bound, m.chi2) for m in result.merges]
    assert got == [(m.left_bound, m.right_bound, float(m.chi2)) for m in expected.merges]
    return result


def tie_heavy_feature(n, seed):
    """A continuous feature (n distinct values) with two interleaved label patterns:
    many pairs have exactly equal chi2 reached by different sums."""
    rng = np.random.default_rng(seed)
    values = np.sort(rng.random(n)) * 100
    block = np.array([1, 2, 1, 2, 3, 3, 1, 1, 2, 3])
    labels = np.tile(block, n // len(block) + 1)[:n]
    flips = rng.random(n) < 0.1
    labels[flips] = rng.integers(1, 4, flips.sum())
    return values, labels


# --------------------------------------------------------------------------------------
# the reference itself, against facts computed by hand and by scipy
# --------------------------------------------------------------------------------------


def test_reference_chi2_hand_computed_and_scipy():
    assert chi2_exact([3, 0], [0, 2]) == 5  # two pure intervals of different classes: N
    assert chi2_exact([2, 4, 0], [1, 2, 0]) == 0  # proportional
    assert chi2_exact([1, 1], [1, 0]) == Fraction(3, 4)
    assert chi2_exact([1, 0, 0], [0, 1, 0], "kerber") == 2 + Fraction(2, 10)
    a, b = [12, 5, 9, 1], [3, 8, 2, 7]
    expected = scipy.stats.chi2_contingency(np.array([a, b]), correction=False)[0]
    assert float(chi2_exact(a, b)) == pytest.approx(expected, rel=1e-12)


def test_reference_merges_by_hand():
    # pairs (1,2) and (2,3) both have chi2 2: the leftmost merges, then [1,1] and [1,0]
    # have chi2 0.75, below 2.5 too
    values, labels = [1.0, 2.0, 3.0], ["a", "b", "a"]
    result = reference_chimerge(values, labels, 2.5)
    assert [m[:2] for m in result.merges] == [(1.0, 2.0), (1.0, 3.0)]
    assert [m.chi2 for m in result.merges] == [2, Fraction(3, 4)]
    assert result.bounds == [1.0] and result.counts == [[2, 1]]
    # strictly below: a pair whose chi2 equals the threshold stays apart
    assert reference_chimerge(values, labels, 2.0).bounds == [1.0, 2.0, 3.0]
    # max_intervals forces the first merge; 0.75 is not below 0.5, so it stops there
    assert reference_chimerge(values, labels, 0.5, max_intervals=2).bounds == [1.0, 3.0]
    assert reference_chimerge(values, labels, 9.0, min_intervals=2).bounds == [1.0, 3.0]
    distinct, counts, classes = count_rows([2.0, 1.0, 2.0], [1, 2, 2], classes=[2, 1, 3])
    assert (distinct, counts, classes) == ([1.0, 2.0], [[1, 0, 0], [1, 1, 0]], [2, 1, 3])


# --------------------------------------------------------------------------------------
# the paper's Table 4
# --------------------------------------------------------------------------------------


def test_table4_examples_stay_14_intervals_with_the_papers_chi2():
    result = chimerge(*table4_examples(), CHI2_THRESHOLD)
    assert result.n_intervals == 14
    np.testing.assert_array_equal(result.bounds, TABLE4.bounds)
    np.testing.assert_array_equal(result.counts, TABLE4.counts)
    np.testing.assert_allclose(result.chi2, TABLE4.chi2, atol=0.05 + 1e-9)
    assert len(result.merges) == 0


def test_the_package_names_the_module_and_its_classes():
    import berkeley

    assert berkeley.chimerge is sys.modules["berkeley.chimerge"]
    assert berkeley.chimerge.chimerge is chimerge
    assert berkeley.ChiMerge is ChiMerge and berkeley.pair_chi2 is pair_chi2
    assert berkeley.chimerge.chimerge(*table4_examples(), CHI2_THRESHOLD).n_intervals == 14


def test_default_threshold_is_the_papers_significance_with_df_9():
    assert SIGNIFICANCE == 0.95  # section 4.1, Table 4
    result = chimerge(*table4_examples())
    assert result.threshold == pytest.approx(scipy.stats.chi2.ppf(0.95, 9))
    assert round(result.threshold, 2) == CHI2_THRESHOLD
    assert result.n_intervals == 14


def test_kerber_convention_adds_0_1_per_empty_cell():
    # the first pair of Table 4 has class 9 empty in both: two cells of 0.1 each
    skip = pair_chi2(TABLE4.counts[0], TABLE4.counts[1])
    kerber = pair_chi2(TABLE4.counts[0], TABLE4.counts[1], empty="kerber")
    assert round(skip, 1) == 73.1
    assert round(kerber, 1) == 73.3
    assert kerber - skip == pytest.approx(0.2)


def test_a_higher_threshold_merges_table4_and_every_final_pair_passes_it():
    result = assert_matches_reference(*table4_examples(), 30.0)
    assert result.n_intervals < 14
    assert (result.chi2 >= 30.0).all()


# --------------------------------------------------------------------------------------
# pair chi2
# --------------------------------------------------------------------------------------


@given(
    st.lists(st.integers(1, 500), min_size=2, max_size=10).flatmap(
        lambda a: st.tuples(
            st.just(a), st.lists(st.integers(1, 500), min_size=len(a), max_size=len(a))
        )
    )
)
def test_pair_chi2_equals_scipy_without_empty_classes(pair):
    a, b = pair
    expected = scipy.stats.chi2_contingency(np.array([a, b]), correction=False)[0]
    assert pair_chi2(a, b) == pytest.approx(expected, rel=1e-9, abs=1e-9)


@given(st.lists(st.tuples(st.integers(0, 30), st.integers(0, 30)), min_size=2, max_size=8))
def test_pair_chi2_is_the_nearest_float_to_the_exact_value(cells):
    a, b = [c[0] for c in cells], [c[1] for c in cells]
    assume(sum(a) > 0 and sum(b) > 0)
    for empty in ("skip", "kerber", "floor"):
        assert pair_chi2(a, b, empty) == float(chi2_exact(a, b, empty))


def test_pair_chi2_hand_computed():
    # two pure intervals of different classes: chi2 = N
    assert pair_chi2([3, 0], [0, 2]) == 5.0
    # proportional intervals: chi2 = 0
    assert pair_chi2([2, 4, 0], [1, 2, 0]) == 0.0
    # a = (1, 1), b = (1, 0): T = 3/2 + 1, chi2 = 3 * 2.5 / 2 - 3 = 0.75
    assert pair_chi2([1, 1], [1, 0]) == 0.75


# --------------------------------------------------------------------------------------
# equality with the exact reference, invariants
# --------------------------------------------------------------------------------------


@both_loops
@pytest.mark.parametrize("seed", range(3))
def test_tie_heavy_continuous_feature_equals_the_exact_reference(seed, compiled):
    values, labels = tie_heavy_feature(300, seed)
    with engine_loop(compiled):
        result = assert_matches_reference(values, labels, 4.6)
    assert len(result.merges) > 200


@both_loops
def test_fraction_keys_give_the_same_result_as_float_keys(compiled):
    values, labels = tie_heavy_feature(400, 7)
    _, counts = engine.count_table(values, labels - 1, 3)
    P, Q = engine.adjacent_keys(counts, "skip")
    with engine_loop(compiled):
        floats = engine.run_heap(counts, P, Q, 5.99, 1, float("inf"), "skip")
    fractions = engine.run_heap(counts, P, Q, 5.99, 1, float("inf"), "skip", exact_keys=True)
    assert vars(floats) == vars(fractions)
    assert len(floats.left) > 300


def test_a_float_collision_falls_back_to_fraction_keys(monkeypatch):
    monkeypatch.setattr(engine, "kernel", None)  # the Python loop's float keys
    values, labels = tie_heavy_feature(300, 8)
    expected = chimerge(values, labels, 4.6)
    float_key, fraction_key = engine._FloatKeys.key, engine._FractionKeys.key
    modes = set()

    def colliding_key(self, p, q, i):
        modes.add("float")
        if len(self.seen) > 20:
            raise engine.CollisionError  # as if two values shared one float
        return float_key(self, p, q, i)

    def counted_fraction_key(self, p, q, i):
        modes.add("fraction")
        return fraction_key(self, p, q, i)

    monkeypatch.setattr(engine._FloatKeys, "key", colliding_key)
    monkeypatch.setattr(engine._FractionKeys, "key", counted_fraction_key)
    got = chimerge(values, labels, 4.6)
    assert modes == {"float", "fraction"}  # the float run raised, the fraction run finished
    np.testing.assert_array_equal(got.bounds, expected.bounds)
    np.testing.assert_array_equal(got.chi2, expected.chi2)
    assert list(got.merges) == list(expected.merges)


@pytest.mark.parametrize("empty", ["kerber", "floor"])
def test_other_empty_conventions_equal_the_reference(empty):
    values, labels = tie_heavy_feature(120, 3)
    assert_matches_reference(values, labels, 4.6, empty=empty)


def test_max_and_min_intervals_equal_the_reference():
    values, labels = table4_examples()
    result = assert_matches_reference(values, labels, CHI2_THRESHOLD, max_intervals=5)
    assert result.n_intervals == 5
    assert result.merges[-1].chi2 >= CHI2_THRESHOLD  # merged past the threshold
    values, labels = tie_heavy_feature(200, 1)
    result = assert_matches_reference(values, labels, 1000.0, min_intervals=7)
    assert result.n_intervals == 7
    assert (result.chi2 < 1000.0).any()  # stopped below the threshold


def test_min_intervals_stops_inside_the_chi2_zero_pass():
    values = np.arange(10.0)
    labels = np.array([1, 1, 1, 1, 2, 2, 2, 1, 1, 2])
    result = assert_matches_reference(values, labels, 100.0, min_intervals=6)
    assert result.n_intervals == 6


labelled_examples = st.integers(2, 60).flatmap(
    lambda n: st.tuples(
        st.lists(st.integers(0, 12), min_size=n, max_size=n),
        st.lists(st.integers(0, 3), min_size=n, max_size=n),
    )
)


@both_loops
@settings(max_examples=60, deadline=None)
@given(labelled_examples, st.sampled_from([0.5, 2.0, 4.6, 7.81, 50.0]))
def test_property_equals_reference_and_invariants(compiled, examples, threshold):
    values, labels = (np.array(v) for v in examples)
    assume(len(set(labels.tolist())) >= 2)
    with engine_loop(compiled):
        result = assert_matches_reference(values.astype(float), labels, threshold)
    assert (result.chi2 >= threshold).all()  # every final pair passes the threshold
    assert result.bounds[0] == values.min() and np.all(np.diff(result.bounds) > 0)
    assert result.counts.sum() == len(values)  # the intervals cover every value
    index = result.interval_of(values)
    for i in range(result.n_intervals):
        in_i = index == i
        assert in_i.any()
        np.testing.assert_array_equal(
            result.counts[i], [(labels[in_i] == c).sum() for c in result.classes]
        )
    assert len(result.merges) == len(set(values.tolist())) - result.n_intervals


@settings(max_examples=30, deadline=None)
@given(labelled_examples, st.randoms(use_true_random=False))
def test_property_result_does_not_depend_on_input_order(examples, random):
    values, labels = (np.array(v) for v in examples)
    assume(len(set(labels.tolist())) >= 2)
    order = list(range(len(values)))
    random.shuffle(order)
    first = chimerge(values, labels, 3.0)
    second = chimerge(values[order], labels[order], 3.0)
    np.testing.assert_array_equal(first.bounds, second.bounds)
    np.testing.assert_array_equal(first.counts, second.counts)
    np.testing.assert_array_equal(first.chi2, second.chi2)
    assert list(first.merges) == list(second.merges)


def test_result_does_not_depend_on_the_order_of_the_classes():
    values, labels = tie_heavy_feature(300, 5)
    relabelled = np.choose(labels - 1, [30, 10, 20])  # same classes, other column order
    first, second = chimerge(values, labels, 4.6), chimerge(values, relabelled, 4.6)
    np.testing.assert_array_equal(first.bounds, second.bounds)
    np.testing.assert_array_equal(first.chi2, second.chi2)


def test_merge_history_replays_to_the_result():
    values, labels = tie_heavy_feature(200, 2)
    result = chimerge(values, labels, 4.6)
    history = result.merges
    start = history.state(0)
    assert len(start.bounds) == 200
    end = history.state(len(history))
    np.testing.assert_array_equal(end.bounds, result.bounds)
    np.testing.assert_array_equal(end.counts, result.counts)
    np.testing.assert_array_equal(end.chi2, result.chi2)
    for s in (1, 50, 120):
        state = history.state(s)
        assert len(state.bounds) == history[s - 1].n_intervals == 200 - s
        assert history[s - 1].left_bound in state.bounds
        assert history[s - 1].right_bound not in state.bounds
    assert history[:3] == [history[0], history[1], history[2]]
    assert [m.step for m in history[-2:]] == [len(history) - 1, len(history)]


def test_count_table_without_a_sort_equals_the_sorted_one():
    rng = np.random.default_rng(4)
    whole = rng.integers(-50, 300, 5000).astype(float)  # whole numbers: bincount alone
    codes = rng.integers(0, 4, 5000)
    bounds, counts = engine.count_table(whole, codes, 4)
    shifted_bounds, shifted_counts = engine.count_table(whole + 0.5, codes, 4)
    np.testing.assert_array_equal(bounds + 0.5, shifted_bounds)
    np.testing.assert_array_equal(counts, shifted_counts)
    np.testing.assert_array_equal(bounds, np.unique(whole))
    assert counts.sum() == 5000 and (counts.sum(axis=1) > 0).all()


def test_explicit_classes_keep_an_empty_column():
    values, labels = [1.0, 2.0, 3.0, 4.0], [1, 1, 3, 3]
    result = chimerge(values, labels, 2.0, classes=[1, 2, 3])
    assert result.counts.shape[1] == 3 and result.counts[:, 1].sum() == 0
    np.testing.assert_array_equal(result.classes, [1, 2, 3])


def test_string_labels_and_nan_drop():
    values = [1.0, 2.0, np.nan, 3.0, 4.0]
    labels = np.array(["far", "far", "near", "near", "near"], dtype=object)
    result = chimerge(values, labels, 2.0, nan="drop")
    assert result.n_dropped == 1
    np.testing.assert_array_equal(result.bounds, [1.0, 3.0])
    np.testing.assert_array_equal(result.classes, ["far", "near"])


# --------------------------------------------------------------------------------------
# the transformer
# --------------------------------------------------------------------------------------


def test_transformer_fit_transform():
    values, labels = table4_examples()
    model = ChiMerge(threshold=CHI2_THRESHOLD)
    assert not hasattr(model, "bounds_")  # the constructor only stores parameters
    index = model.fit_transform(values.reshape(-1, 1), labels)
    np.testing.assert_array_equal(model.bounds_[0], TABLE4.bounds)
    assert model.n_intervals_.tolist() == [14] and model.n_features_in_ == 1
    assert model.results_[0].chi2.shape == (13,)
    expected = np.repeat(np.arange(14), TABLE4.counts.sum(axis=1))
    np.testing.assert_array_equal(index, expected.reshape(-1, 1))
    got = model.transform([[-1.0], [0.0], [2.9], [3.0], [1e9]])
    np.testing.assert_array_equal(got, [[0], [0], [0], [1], [13]])
    assert model.get_params()["threshold"] == CHI2_THRESHOLD
    assert repr(model) == "ChiMerge(threshold=16.92)"


def test_transformer_cuts_each_column_as_chimerge_cuts_it_alone():
    values, labels = tie_heavy_feature(300, 6)
    rng = np.random.default_rng(6)
    X = np.column_stack([values, rng.permutation(values), np.round(values / 10)])
    model = ChiMerge(4.6, max_intervals=12).fit(X, labels)
    for j in range(3):
        alone = chimerge(X[:, j], labels, 4.6, max_intervals=12)
        np.testing.assert_array_equal(model.bounds_[j], alone.bounds)
        np.testing.assert_array_equal(model.results_[j].counts, alone.counts)
        assert list(model.results_[j].merges) == list(alone.merges)
    probe = rng.uniform(-5, 105, (50, 3))
    expected = np.column_stack([model.results_[j].interval_of(probe[:, j]) for j in range(3)])
    np.testing.assert_array_equal(model.transform(probe), expected)
    assert model.get_feature_names_out().tolist() == ["x0", "x1", "x2"]
    names = model.get_feature_names_out(["f3", "f1", "f9"])
    assert names.tolist() == ["f3", "f1", "f9"]


def test_transformer_clones_and_is_tuned_in_a_pipeline():
    # The class is 0, 1, 2 as x is cut at 5 and 8: ChiMerge finds those cuts, and its
    # one-hot states let a linear model classify every example it was fitted on; two
    # intervals cannot hold three classes apart, so the search keeps three.
    rng = np.random.default_rng(2)
    x = rng.uniform(0, 10, 600)
    y = np.digitize(x, [5.0, 8.0])
    model = ChiMerge(significance=0.9)
    copy = clone(model)
    assert copy is not model and copy.get_params() == model.get_params()
    pipeline = make_pipeline(
        ChiMerge(), OneHotEncoder(handle_unknown="ignore"), LogisticRegression(C=100.0)
    )
    grid = {"chimerge__significance": [0.9, 0.99], "chimerge__max_intervals": [2, 3]}
    search = GridSearchCV(pipeline, grid, cv=3).fit(x.reshape(-1, 1), y)
    assert search.best_params_["chimerge__max_intervals"] == 3
    two = search.cv_results_["param_chimerge__max_intervals"] == 2
    assert (search.cv_results_["mean_test_score"][two] < search.best_score_).all()
    assert search.score(x.reshape(-1, 1), y) == 1.0  # refitted on every example
    cut = search.best_estimator_.named_steps["chimerge"]
    np.testing.assert_array_equal(cut.bounds_[0], [x.min(), x[x >= 5].min(), x[x >= 8].min()])
    assert not hasattr(pipeline.steps[0][1], "bounds_")  # the search fitted clones


def test_transformer_errors():
    with pytest.raises(NotFittedError, match="not fitted"):
        ChiMerge().transform([[1.0]])
    with pytest.raises(ValueError, match="Expected 2D array, got 1D array"):
        ChiMerge().fit(np.arange(3.0), [1, 2, 1])  # the function chimerge takes 1-D
    with pytest.raises(ValueError, match="requires y to be passed"):
        ChiMerge().fit(np.zeros((3, 1)), None)
    with pytest.raises(ValueError, match="Invalid parameter 'treshold'"):
        ChiMerge().set_params(treshold=3)
    values, labels = table4_examples()
    model = ChiMerge().fit(values.reshape(-1, 1), labels)
    with pytest.raises(ValueError, match="Input X contains NaN"):
        model.transform([[np.nan]])
    with pytest.raises(ValueError, match="X has 2 features, but ChiMerge is expecting 1"):
        model.transform(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="labels must not contain NaN"):
        ChiMerge().fit([[1.0], [2.0]], [1.0, np.nan])


def test_transformer_nan_drop_leaves_the_example_out_of_its_column_only():
    X = np.array([[1.0, 1.0], [2.0, np.nan], [3.0, 3.0], [4.0, 4.0]])
    model = ChiMerge(2.0, nan="drop").fit(X, ["a", "a", "b", "b"])
    assert [r.n_dropped for r in model.results_] == [0, 1]
    assert [r.counts.sum() for r in model.results_] == [4, 3]


# scikit-learn's own checks. None is expected to fail: each column of X is cut on its
# own by y (target_tags.required), and the output is interval indices, not a dtype of X
# (transformer_tags.preserves_dtype = []). Were one ever to fail for a reason that
# cannot apply to ChiMerge, it would be listed here with that reason, as scikit-learn
# lists its own (expected_failed_checks).
EXPECTED_FAILED_CHECKS: dict[str, str] = {}


@parametrize_with_checks(
    [ChiMerge(), ChiMerge(significance=0.9, max_intervals=3, empty="kerber")],
    expected_failed_checks=lambda estimator: EXPECTED_FAILED_CHECKS,
)
def test_scikit_learn_conventions(estimator, check):
    check(estimator)


def test_scipy_was_imported_with_its_array_api_support() -> None:
    # conftest.py sets SCIPY_ARRAY_API=1 first; without it scikit-learn refuses dispatch
    # and its array-API checks never run
    import sklearn

    with sklearn.config_context(array_api_dispatch=True):
        assert sklearn.get_config()["array_api_dispatch"]


# --------------------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"values": [1.0, 2.0], "labels": [1, 2, 1]}, ValueError, "same length"),
        ({"values": [], "labels": []}, ValueError, "values must hold at least 1"),
        ({"values": [1.0, np.nan], "labels": [1, 2]}, ValueError, "values must not contain NaN"),
        (
            {"values": [1.0, 2.0], "labels": [1.0, np.nan]},
            ValueError,
            "labels must not contain NaN",
        ),
        ({"values": [1.0, np.inf], "labels": [1, 2]}, ValueError, "values must be finite"),
        ({"values": [1.0, 2.0], "labels": [1, 1]}, ValueError, "at least 2 classes"),
        (
            {"values": [1.0, 2.0], "labels": [1, 2], "threshold": 0},
            ValueError,
            "threshold must be > 0",
        ),
        ({"values": [1.0, 2.0], "labels": [1, 2], "threshold": -3}, ValueError, "threshold"),
        (
            {"values": [1.0, 2.0], "labels": [1, 2], "significance": 1.0},
            ValueError,
            r"significance must be in \(0, 1\)",
        ),
        ({"values": [1.0, 2.0], "labels": [1, 2], "significance": 0}, ValueError, "significance"),
        (
            {"values": [1.0, 2.0], "labels": [1, 2], "threshold": 3, "significance": 0.9},
            ValueError,
            "not both",
        ),
        (
            {"values": [1.0, 2.0], "labels": [1, 2], "empty": "zero"},
            ValueError,
            "empty must be one of",
        ),
        (
            {"values": [1.0, 2.0], "labels": [1, 2], "nan": "ignore"},
            ValueError,
            "nan must be one of",
        ),
        ({"values": [1.0, 2.0], "labels": [1, 2], "min_intervals": 0}, ValueError, "min_intervals"),
        (
            {"values": [1.0, 2.0], "labels": [1, 2], "min_intervals": 4, "max_intervals": 3},
            ValueError,
            "min_intervals",
        ),
        (
            {"values": [1.0, 2.0], "labels": [1, 2], "max_intervals": 2.5},
            TypeError,
            "max_intervals must be an int",
        ),
        ({"values": [1.0, 2.0], "labels": [1, 5], "classes": [1, 2]}, ValueError, "not in classes"),
        (
            {"values": [1.0, 2.0], "labels": [1, 2], "classes": [1, 1, 2]},
            ValueError,
            "classes must not repeat",
        ),
        ({"values": ["a", "b"], "labels": [1, 2]}, TypeError, "values must hold real numbers"),
        ({"values": [[1.0], [2.0]], "labels": [1, 2]}, ValueError, "values must be 1-D"),
    ],
)
def test_bad_input_names_the_argument(kwargs, error, match):
    with pytest.raises(error, match=match):
        chimerge(**kwargs)


@pytest.mark.parametrize(
    ("a", "b", "match"),
    [
        ([1, 2], [1, 2, 3], "same length"),
        ([0, 0], [1, 2], "counts_a must hold at least one example"),
        ([1, -1], [1, 2], "counts_a must hold non-negative integer"),
        ([1, 2], [1.5, 2], "counts_b must hold non-negative integer"),
        ([1, 2], [np.nan, 2], "counts_b must be finite"),
    ],
)
def test_pair_chi2_bad_input(a, b, match):
    with pytest.raises(ValueError, match=match):
        pair_chi2(a, b)


# --------------------------------------------------------------------------------------
# the engine merges exactly as one merge at a time does (hypothesis)
# --------------------------------------------------------------------------------------


def _pairs_chi2(values, labels):
    """Exact chi2 of every initial adjacent pair, by the reference."""
    _, counts, _ = count_rows(values, labels)
    return [chi2_exact(a, b) for a, b in zip(counts[:-1], counts[1:], strict=True)]


random_examples = st.integers(2, 80).flatmap(
    lambda n: st.tuples(
        st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=n, max_size=n),
        st.lists(st.integers(1, 4), min_size=n, max_size=n),
    )
)


@both_loops
@settings(max_examples=60, deadline=None)
@given(random_examples, st.floats(0.05, 30.0))
def test_property_random_continuous_features_equal_the_reference(compiled, examples, threshold):
    values, labels = (np.array(v) for v in examples)
    assume(len(set(labels.tolist())) >= 2)
    with engine_loop(compiled):
        assert_matches_reference(values, labels, threshold)


# Tie-heavy: a short repeating label pattern gives many pairs of exactly equal chi2,
# reached by different sums; the leftmost must merge first every time.
tie_heavy_examples = st.tuples(
    st.lists(st.integers(1, 3), min_size=2, max_size=6),  # the repeated block of labels
    st.integers(10, 120),  # examples
    st.integers(1, 4),  # examples per distinct value
    st.randoms(use_true_random=False),
)


@both_loops
@settings(max_examples=40, deadline=None)
@given(tie_heavy_examples, st.sampled_from([0.5, 1.0, 2.0, 3.0, 4.6, 9.0]))
def test_property_tie_heavy_features_equal_the_reference(compiled, example, threshold):
    block, n, per_value, random = example
    labels = np.tile(block, n // len(block) + 1)[:n]
    for i in random.sample(range(n), n // 10):  # a few flips break the pattern
        labels[i] = random.choice([1, 2, 3])
    values = np.arange(n) // per_value * 0.5
    assume(len(set(labels.tolist())) >= 2)
    with engine_loop(compiled):
        assert_matches_reference(values, labels, threshold)


@both_loops
@settings(max_examples=60, deadline=None)
@given(labelled_examples, st.data())
def test_property_threshold_equal_to_a_chi2_equals_the_reference(compiled, examples, data):
    # Adversarial: the threshold is (the float nearest) one of the pairs' own chi2, so
    # "strictly below" is decided on exact values at, or a rounding error from, equality.
    values, labels = (np.array(v) for v in examples)
    assume(len(set(labels.tolist())) >= 2)
    positive = sorted({c for c in _pairs_chi2(values.astype(float), labels) if c > 0})
    assume(positive)
    exact = data.draw(st.sampled_from(positive))
    threshold = data.draw(st.sampled_from([float(exact), np.nextafter(float(exact), 0)]))
    options = data.draw(
        st.sampled_from([{}, {"min_intervals": 2}, {"max_intervals": 3}, {"empty": "kerber"}])
    )
    with engine_loop(compiled):
        assert_matches_reference(values.astype(float), labels, threshold, **options)


@both_loops
def test_large_counts_beyond_int64_equal_the_reference(compiled):
    # Each value holds thousands of examples: chi2's exact numerators and denominators
    # leave int64 and the vectorised first pass must hand those pairs to Python ints.
    rng = np.random.default_rng(11)
    values = np.repeat(np.arange(40.0), rng.integers(2000, 6000, 40))
    labels = rng.integers(1, 8, len(values))
    with engine_loop(compiled):
        result = assert_matches_reference(values, labels, 14.07)
    assert len(result.merges) > 10


# --------------------------------------------------------------------------------------
# the package's names, and the transformer's parameters
# --------------------------------------------------------------------------------------


def test_transformer_parameters_are_the_functions_options():
    import inspect

    options = [
        name
        for name, p in inspect.signature(chimerge).parameters.items()
        if name not in ("values", "labels")
    ]
    model = ChiMerge(3.0, classes=np.array([1, 2, 3]), empty="kerber")
    assert list(model.get_params()) == sorted(options)  # scikit-learn sorts them
    assert repr(model) == "ChiMerge(classes=array([1, 2, 3]), empty='kerber', threshold=3.0)"
    assert repr(ChiMerge()) == "ChiMerge()"
    assert model.set_params(nan="drop").nan == "drop"
    with pytest.raises(TypeError):
        ChiMerge(3.0, 0.9)  # everything after threshold is keyword-only


def test_the_compiled_loop_hands_numbers_too_large_back_to_python():
    require_the_compiled_loop()
    rng = np.random.default_rng(5)
    small = rng.integers(0, 20, (300, 4))
    small[:, 0] += 1  # no empty interval
    P, Q = engine.adjacent_keys(small, "skip")
    assert engine._run_kernel(small, P, Q, 7.81, 1, float("inf")) is not None  # it runs
    huge = small * 2**40  # products of three counts pass 2**126
    P, Q = engine.adjacent_keys(huge, "skip")
    assert engine._run_kernel(huge, P, Q, 7.81, 1, float("inf")) is None
    compiled = engine.merge(huge, 7.81, 1, float("inf"), "skip")
    with engine_loop(False):
        python = engine.merge(huge, 7.81, 1, float("inf"), "skip")
    for got, expected in zip([*compiled[0], *compiled[1:]], [*python[0], *python[1:]], strict=True):
        np.testing.assert_array_equal(got, expected)


def test_the_grading_blocks_every_chimerge_function_by_a_name_that_exists():
    # The sandbox switches these off while a learner's answer runs, and skips a name
    # that does not resolve: a rename here must not silently unblock one.
    from berkeley.grading import EXERCISES
    from berkeley.grading.sandbox import resolve

    for exercise_id in ("pair_chi2", "chimerge"):
        for dotted in EXERCISES[exercise_id].own:
            assert callable(resolve(dotted)), dotted
    assert "berkeley._chimerge_reference.reference_chimerge" in EXERCISES["chimerge"].own


@both_loops
def test_chi2_that_differ_past_the_last_float_digit_are_still_ordered_exactly(compiled):
    # Adversarial: six pairs whose chi2 differ by 2**-60 of their value, so that their
    # nearest floats are equal (the Python loop must redo it with fractions) and the
    # compiled loop's quick look in doubles cannot tell them apart. One merge only.
    counts = np.array([[3, 1], [1, 2], [2, 2], [1, 4], [5, 1], [2, 3], [1, 1]])
    offsets = [5, 2, 7, 2, 9, 4]  # the lowest, 2, twice: the leftmost (pair 1) merges
    P = [2**60 + d for d in offsets]
    Q = [2**60] * len(offsets)
    with engine_loop(compiled):
        done = engine.run_heap(counts, P, Q, 100.0, len(counts) - 1, float("inf"), "skip")
    assert (done.left, done.right) == ([1], [2])
    assert done.chi2 == [1.0]  # the float nearest 1 + 2**-59


@settings(max_examples=60, deadline=None)
@given(labelled_examples, st.floats(0.05, 80.0))
def test_one_history_merged_to_one_interval_holds_the_intervals_at_every_threshold(
    examples, threshold
):
    values, labels = (np.array(v) for v in examples)
    if len(set(labels.tolist())) < 2:
        return
    merges = chimerge(values.astype(float), labels, 1.0, max_intervals=1).merges
    direct = chimerge(values.astype(float), labels, threshold)  # ChiMerge run at threshold
    state = merges.state(merges.merges_at(threshold))
    np.testing.assert_array_equal(state.bounds, direct.bounds)
    np.testing.assert_array_equal(state.counts, direct.counts)
    assert len(merges.state(len(merges)).bounds) == 1  # merged down to one interval


def test_merges_at_by_hand():
    # two values of class 1, then two of class 2: the pure pairs merge first (chi2 0),
    # then the last pair (chi2 = N = 4, two pure intervals)
    merges = chimerge([1.0, 2.0, 3.0, 4.0], [1, 1, 2, 2], 1.0, max_intervals=1).merges
    assert merges.chi2.tolist() == [0.0, 0.0, 4.0]
    assert [merges.merges_at(t) for t in (0.5, 4.0, 4.5)] == [2, 2, 3]
    with pytest.raises(ValueError, match="threshold must be > 0, got 0.0"):
        merges.merges_at(0.0)
