"""The exercises: each one's cases (visible and hidden), reference, comparison and hints.

:data:`EXERCISES` maps an exercise's id to its :class:`~.spec.Exercise`, in the order
of the notebooks in ``exercises/``: the course's, each exercise after the chapter that
teaches it. The registry imports nothing from the rest of
:mod:`berkeley.grading`'s phases but the sandbox's message types (:mod:`..sandbox.protocol`).
"""

from __future__ import annotations

from .chimerge_cases import CHIMERGE, PAIR_CHI2
from .features_cases import BLOB_FEATURES
from .qlearning_cases import EPSILON_GREEDY, Q_UPDATE
from .selection_cases import PEARSON_R, VARIATION
from .selection_rule_cases import SELECTION_RULE
from .spec import Case, Exercise, Hint
from .states_cases import INTERVAL_STATE
from .stimulus_cases import DISCOUNTED_STIMULUS, STIMULUS_CLASS

EXERCISES: dict[str, Exercise] = {
    ex.id: ex
    for ex in (
        BLOB_FEATURES,
        DISCOUNTED_STIMULUS,
        STIMULUS_CLASS,
        PEARSON_R,
        VARIATION,
        SELECTION_RULE,
        PAIR_CHI2,
        CHIMERGE,
        INTERVAL_STATE,
        Q_UPDATE,
        EPSILON_GREEDY,
    )
}

__all__ = ["EXERCISES", "Case", "Exercise", "Hint"]
