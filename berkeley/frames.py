"""Which frames enter the tables: the frame rule (an open point of the paper).

The paper pools "all steps of all touch-ended series" for Tables 2-4, but in a frame
without the ball its red x and red y are undefined, and it never says what it did with
such frames. Two readings:

- ``"all"``: every step enters; a frame without the ball has f3 = 0 and f1, f2 at the
  image centre (:mod:`berkeley.features`);
- ``"ball"``: only the frames in which the ball is seen (f3 > 0) enter Tables 2-4.

Table 4 decides between them for a camera that looks ahead. Its first interval,
``[0, 3)``, holds 85 of its 2,381 rows, so under ``"all"`` at most 3.6 % of the paper's
frames lacked the ball. A random walk with a forward camera sees the ball in about half
of its frames, so under ``"all"`` the first interval would hold half the sample; under
``"ball"`` it holds the frames of the smallest balls, as the paper's does. A camera
that sees all round (:class:`berkeley.config.PanoramaConfig` with ``hfov_deg=360``)
sees the ball in nearly every frame, where the two readings barely differ.

The library's default is the default scenario's, ``"ball"`` (:data:`FRAMES`,
:data:`berkeley.scenario.DEFAULT`), with a forward pinhole; notebook 06 shows what
``"all"`` does to the same world. The rule shapes only the tables: the robot still
lives through every frame, and its states (:func:`berkeley.states.state_spaces`) give
"no ball in view" a state of its own when the intervals start above 0.
"""

from __future__ import annotations

from berkeley._validate import check_choice, check_instance
from berkeley.experiment import Dataset
from berkeley.scenario import DEFAULT, FRAME_RULES

FRAMES: str = DEFAULT.frames  # the library's reading (module docstring)


def table_frames(dataset: Dataset, frames: str = FRAMES) -> Dataset:
    """The rows of ``dataset`` that enter Tables 2-4 under the frame rule ``frames``.

    Parameters
    ----------
    dataset : Dataset
        Every step of the touch-ended series (:func:`berkeley.experiment.run_experiment`).
    frames : {"all", "ball"}
        ``"all"``: every row; ``"ball"``: the rows with the ball in view (f3 > 0).

    Returns
    -------
    Dataset
        The kept rows; the series count and the action count are the whole run's.

    Examples
    --------
    >>> import numpy as np
    >>> from berkeley.experiment import run_experiment
    >>> data = run_experiment(2000, seed=0, use_cache=False)
    >>> seen = table_frames(data, "ball")
    >>> bool(np.all(seen.feature("f3") > 0)), seen.n_series == data.n_series
    (True, True)
    >>> len(table_frames(data, "all")) == len(data)
    True
    """
    dataset = check_instance("dataset", dataset, Dataset)
    frames = check_choice("frames", frames, FRAME_RULES)
    if frames == "all":
        return dataset
    return dataset.where(dataset.feature("f3") > 0)
