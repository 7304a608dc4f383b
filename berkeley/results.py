"""What one run of the paper's pipeline found: :class:`Results`, and what each stage gave.

:func:`berkeley.reproduce.run` fills it, stage by stage (:class:`Analysis`, steps 2 and
3; :class:`Behaviour`, step 4), each by name; :mod:`berkeley.report` writes
``results.json``, ``report.md`` and the figures from it. It lives apart from both so
that neither has to import the other to name it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from berkeley.chimerge import ChiMergeResult
from berkeley.experiment import Dataset
from berkeley.fidelity import Fidelity
from berkeley.qlearning import Evaluation
from berkeley.reaching import Episode, ReachResult, ReachSettings
from berkeley.scenario import Scenario
from berkeley.selection import SelectionResult
from berkeley.states import StateSpace

__all__ = ["Analysis", "Behaviour", "Results"]


@dataclass(frozen=True)
class Analysis:
    """Steps 2 and 3 on the frames in the tables (:func:`berkeley.reproduce.run`).

    Attributes
    ----------
    selection : SelectionResult
        Tables 2 and 3 and the rule's verdict (eq. 1).
    fit : Fidelity
        The run against the paper's pattern and fingerprints.
    state_feature : str
        The feature the states are cut from.
    sample, table4 : Dataset, ChiMergeResult
        Table 4's sample and ChiMerge's intervals on it (eq. 2).
    growth : list of (int, int)
        ``(examples, intervals)``: ChiMerge on ever larger samples.
    """

    selection: SelectionResult
    fit: Fidelity
    state_feature: str
    sample: Dataset
    table4: ChiMergeResult
    growth: list[tuple[int, int]]


@dataclass(frozen=True)
class Behaviour:
    """Step 4: Q-learning (eq. 3) on the constructed states.

    Attributes
    ----------
    spaces, runs : the state spaces and, per space, one Q-learning run per seed.
    random_run : Evaluation
        The random policy from the same starts.
    episode, episode_space : Episode, str
        Figure 5: the best space's greedy series from the first evaluation start.
    """

    spaces: Mapping[str, StateSpace]
    runs: Mapping[str, list[ReachResult]]
    random_run: Evaluation
    episode: Episode
    episode_space: str


@dataclass(frozen=True)
class Results:
    """Everything one run of the pipeline found, in the paper's order.

    Attributes
    ----------
    scenario : Scenario
        The world, its series rules and its frame rule (:mod:`berkeley.scenario`).
    settings, seed : the Q-learning settings and the run's seed.
    data : Dataset
        The touch-ended series of the experiment: every step the robot lived.
    tables : Dataset
        The rows of ``data`` the scenario's frame rule (:mod:`berkeley.frames`) lets into
        Tables 2-4, on which the selection, ChiMerge and the fingerprints are measured.
    selection : SelectionResult
        Tables 2 and 3 and the rule's verdict (eq. 1).
    fit : Fidelity
        The run against the paper's pattern and fingerprints.
    state_feature : str
        The feature the states are cut from: always f3, the paper's (what our rule
        selects is in ``selection``).
    sample, table4 : Dataset, ChiMergeResult
        Table 4's sample and ChiMerge's intervals on it (eq. 2).
    growth : list of (int, int)
        ``(examples, intervals)``: ChiMerge on ever larger samples.
    spaces, runs : the state spaces and, per space, one Q-learning run per seed (eq. 3).
    random_run : Evaluation
        The random policy from the same starts (:func:`berkeley.reaching.random_baseline`).
    episode, episode_space : Episode, str
        Figure 5: the best space's greedy series from the first evaluation start.
    elapsed_s : float
        Wall-clock seconds of the run.
    """

    scenario: Scenario
    settings: ReachSettings
    seed: int
    data: Dataset
    tables: Dataset
    selection: SelectionResult
    fit: Fidelity
    state_feature: str
    sample: Dataset
    table4: ChiMergeResult
    growth: list[tuple[int, int]]
    spaces: Mapping[str, StateSpace]
    runs: Mapping[str, list[ReachResult]]
    random_run: Evaluation
    episode: Episode
    episode_space: str
    elapsed_s: float
