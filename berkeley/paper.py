"""The paper's own numbers, loaded from the CSV files shipped in ``berkeley/paper/``.

Everything here is a number printed in the paper (section 4, Tables 2-4), so tests and
notebooks can put our results beside them without retyping:

- :data:`TABLE2`: the variance of each feature f1..f9 (Table 2);
- :data:`TABLE3`: Pearson r of each feature with the stimulus, eq. (1) (Table 3);
- :data:`TABLE4`: ChiMerge on f3 at significance 0.95 (Table 4): 14 intervals, their
  lower bounds, class frequencies and chi2 with the next interval, eq. (2);
- :data:`SIGNIFICANCE`, that 0.95: the one significance constant, also the default of
  :func:`berkeley.chimerge.chimerge` and :class:`berkeley.chimerge.ChiMerge`;
- the experiment's size: :data:`RANDOM_ACTIONS` random actions (a count, 58,223; the
  five actions themselves are :data:`berkeley.config.ACTIONS`), :data:`TOUCH_SERIES`
  series.

References
----------
The course's sources, cited here and only here (the other modules name them and refer
to this list):

.. [1] The paper this course rebuilds: *An architecture for a cognitive robot based on
   tactile and visual information*, a RoboCup robot that selects its visual features
   by their correlation with a discounted tactile stimulus. (The title is its
   abstract's words: the copy the course works from has no title page; see
   ``book/references.md``.)
.. [2] R. Kerber, "ChiMerge: Discretization of numeric attributes", in *Proceedings of
   the Tenth National Conference on Artificial Intelligence (AAAI-92)*, pp. 123-128,
   AAAI Press, 1992.
.. [3] C. J. C. H. Watkins and P. Dayan, "Q-learning", *Machine Learning* 8(3-4),
   pp. 279-292, 1992.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from importlib import resources

import numpy as np

RANDOM_ACTIONS = 58223  # random actions in the paper's experiment (section 4.1)
TOUCH_SERIES = 459  # action series ended by touching the ball
SIGNIFICANCE = 0.95  # ChiMerge's significance level in Table 4
CHI2_THRESHOLD = 16.92  # chi2.ppf(0.95, df=9), as the paper rounds it
TABLE4_EXAMPLES = 2381  # examples counted in Table 4 (the sum of its frequencies)


def _read(name: str) -> list[dict[str, str]]:
    text = (resources.files("berkeley") / "paper" / name).read_text(encoding="utf-8")
    return list(csv.DictReader(text.splitlines()))


def _frozen(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class Table4:
    """ChiMerge's result on f3 in the paper (Table 4); arrays are read-only.

    Attributes
    ----------
    bounds : numpy.ndarray
        ``(14,)``: lower bound of each of the 14 intervals of f3 (red area), ascending.
    counts : numpy.ndarray
        ``(14, 10)`` ints: examples of stimulus class 1..10 in each interval.
    chi2 : numpy.ndarray
        ``(13,)``: chi2 of each interval with the next one, as printed.
    """

    bounds: np.ndarray
    counts: np.ndarray
    chi2: np.ndarray


_table2 = _read("table2_variance.csv")
_table3 = _read("table3_correlation.csv")
_table4 = _read("table4_chimerge.csv")

FEATURE_IDS: tuple[str, ...] = tuple(row["feature"] for row in _table2)
FEATURE_NAMES: tuple[str, ...] = tuple(row["name"] for row in _table2)
TABLE2: dict[str, float] = {row["feature"]: float(row["variance"]) for row in _table2}
TABLE3: dict[str, float] = {row["feature"]: float(row["r"]) for row in _table3}
TABLE4 = Table4(
    bounds=_frozen(np.array([float(row["interval_lower_bound"]) for row in _table4])),
    counts=_frozen(np.array([[int(row[f"class{k}"]) for k in range(1, 11)] for row in _table4])),
    chi2=_frozen(np.array([float(row["chi2_with_next"]) for row in _table4[:-1]])),
)


def table4_examples() -> tuple[np.ndarray, np.ndarray]:
    """Examples rebuilt from Table 4's frequencies: ``(values, labels)``.

    Each interval's count of class ``k`` becomes that many examples with value the
    interval's lower bound and label ``k`` (1..10). ChiMerge on them starts from the
    paper's 14 intervals, which is how the tests check eq. (2) against Table 4.

    Returns
    -------
    values : numpy.ndarray
        ``(2381,)`` floats, ascending.
    labels : numpy.ndarray
        ``(2381,)`` ints in 1..10.
    """
    cells = TABLE4.counts.ravel()
    values = np.repeat(np.repeat(TABLE4.bounds, TABLE4.counts.shape[1]), cells)
    labels = np.repeat(np.tile(np.arange(1, 11), len(TABLE4.bounds)), cells)
    return values, labels
