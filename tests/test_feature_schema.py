"""One feature schema: ids, names, areas, scales and bounds come from one table.

Independent facts used: the paper's Table 2 (ids and names, berkeley/paper), moments
and images worked by hand.
"""

from __future__ import annotations

import numpy as np

from berkeley import paper
from berkeley.config import BALL, FLOOR, SKY, WALL
from berkeley.features import (
    AREA_OF,
    AREAS,
    COLOUR_CODES,
    COLOURS,
    FEATURE_IDS,
    FEATURE_NAMES,
    FEATURES,
    from_moments,
    label_features,
    label_moments,
    observation_high,
    scales,
)


def test_the_schema_is_the_papers_table_2() -> None:
    assert FEATURE_IDS == paper.FEATURE_IDS
    assert FEATURE_NAMES == paper.FEATURE_NAMES
    assert AREAS == ("f3", "f6", "f9")
    assert COLOURS == ("red", "green", "white")
    assert COLOUR_CODES == {"red": BALL, "green": FLOOR, "white": WALL}


def test_each_feature_knows_its_area() -> None:
    assert AREA_OF == {
        **dict.fromkeys(("f1", "f2", "f3"), "f3"),
        **dict.fromkeys(("f4", "f5", "f6"), "f6"),
        **dict.fromkeys(("f7", "f8", "f9"), "f9"),
    }
    assert [f.is_area for f in FEATURES] == [f in AREAS for f in FEATURE_IDS]


def test_features_from_moments_by_hand() -> None:
    # a 5 x 4 image: red pixels at (1, 0) and (3, 2); no green; white at (4, 3)
    moments = [(2, 1 + 3, 0 + 2), (0, 0, 0), (1, 4, 3)]
    expected = [2.0, 1.0, 2.0, 2.0, 1.5, 0.0, 4.0, 3.0, 1.0]  # green absent: the centre
    assert from_moments(moments, 5, 4).tolist() == expected


def test_a_label_image_gives_its_moments_and_features() -> None:
    labels = np.full((4, 5), SKY, np.uint8)
    labels[0, 1] = labels[2, 3] = BALL
    labels[3, 4] = WALL
    assert label_moments(labels) == [(2, 4, 2), (0, 0, 0), (1, 4, 3)]
    assert label_features(labels).tolist() == [2.0, 1.0, 2.0, 2.0, 1.5, 0.0, 4.0, 3.0, 1.0]


def test_scales_and_observation_bounds_by_hand() -> None:
    areas = {"f3": 10.0, "f6": 20.0, "f9": 30.0}
    assert scales((32, 24), areas).tolist() == [32, 24, 10, 32, 24, 20, 32, 24, 30]
    assert observation_high(32, 24).tolist() == [31, 23, 768] * 3


def test_no_other_module_restates_the_schema() -> None:
    # the copies that were removed: areas by stride or by list, the bounds by repetition
    from pathlib import Path

    import berkeley

    copies = ("2::3]", '("f3", "f6", "f9")', "AREA_OF = {", "width * height] * 3")
    for path in Path(berkeley.__file__).parent.rglob("*.py"):
        if path.name != "features.py":
            text = path.read_text(encoding="utf-8")
            assert not [c for c in copies if c in text], path
