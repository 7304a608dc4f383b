"""The blob features f1..f9 (berkeley.features), on images whose answer is known.

Synthetic images are painted with numpy slicing, never with the code under test, and
their centroids and areas are worked out by hand (or by numpy's own index arithmetic).
"""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_pinhole_kernel import require_the_kernel

from berkeley import features
from berkeley.cameras import make_camera
from berkeley.cameras.labels import PALETTE, paint
from berkeley.config import (
    BACKGROUND,
    BLUE,
    GREEN,
    PINHOLE_CAMERA,
    RED,
    REGION_COLOURS,
    REGIONS,
    WHITE,
    YELLOW,
    WorldConfig,
)
from berkeley.features import (
    FEATURE_IDS,
    FEATURE_NAMES,
    TOLERANCE,
    blob_features,
    colour_masks,
    feature_table,
    label_features,
)


def canvas(height: int = 120, width: int = 160) -> np.ndarray:
    image = np.empty((height, width, 3), np.uint8)
    image[:] = BACKGROUND
    return image


def test_ids_and_names_follow_the_paper():
    assert FEATURE_IDS == tuple(f"f{i}" for i in range(1, 10))
    assert FEATURE_NAMES[:3] == ("red x", "red y", "red area")
    assert FEATURE_NAMES[3:6] == ("green x", "green y", "green area")
    assert FEATURE_NAMES[6:] == ("white x", "white y", "white area")


def test_rectangles_give_hand_computed_centroids_and_areas():
    image = canvas()
    image[10:20, 40:44] = RED  # rows 10..19, columns 40..43
    image[100:120, 0:160] = GREEN  # the bottom 20 rows
    image[0:2, 150:160] = WHITE  # a 2 x 10 strip, top right
    expected = [
        41.5, 14.5, 40.0,  # red: (40 + 43) / 2, (10 + 19) / 2, 10 * 4
        79.5, 109.5, 3200.0,  # green: (0 + 159) / 2, (100 + 119) / 2, 20 * 160
        154.5, 0.5, 20.0,  # white
    ]  # fmt: skip
    assert blob_features(image).tolist() == expected


def test_one_colour_in_two_places_is_one_region():
    image = canvas()
    image[0:2, 0:2] = WHITE  # 4 pixels with centroid (0.5, 0.5)
    image[10:12, 20:24] = WHITE  # 8 pixels with centroid (21.5, 10.5)
    x, y, area = blob_features(image)[6:]
    assert (x, y, area) == ((4 * 0.5 + 8 * 21.5) / 12, (4 * 0.5 + 8 * 10.5) / 12, 12.0)


def test_a_disc_is_centred_on_its_centre():
    yy, xx = np.mgrid[:120, :160]
    disc = (xx - 70) ** 2 + (yy - 40) ** 2 <= 15**2
    image = canvas()
    image[disc] = RED
    assert blob_features(image)[:3].tolist() == [70.0, 40.0, float(disc.sum())]


def test_absent_colours_read_as_the_image_centre_with_area_zero():
    image = canvas(7, 5)  # H = 7, W = 5: the centre is ((5 - 1) / 2, (7 - 1) / 2)
    assert blob_features(image).tolist() == [2.0, 3.0, 0.0] * 3
    image[0, 0] = GREEN
    assert blob_features(image).tolist() == [2.0, 3.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 0.0]


def test_goal_and_background_colours_are_no_feature():
    image = canvas()
    image[:40] = BLUE
    image[40:80] = YELLOW
    assert blob_features(image)[2::3].tolist() == [0.0, 0.0, 0.0]


def test_noise_within_the_tolerance_changes_nothing():
    image = canvas()
    image[30:60, 20:90] = RED
    image[60:, :] = GREEN
    image[:30, 100:] = WHITE
    clean = blob_features(image)
    rng = np.random.default_rng(3)
    noise = rng.integers(-TOLERANCE, TOLERANCE + 1, size=image.shape)
    noisy = np.clip(image.astype(int) + noise, 0, 255).astype(np.uint8)
    assert np.array_equal(blob_features(noisy), clean)
    # JPEG at quality 90 blurs only the regions' edges: less is lost than their perimeters
    _, jpeg = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 90])
    decoded = blob_features(cv2.imdecode(jpeg, cv2.IMREAD_COLOR))
    perimeters = np.array([2 * (30 + 70), 160, 2 * (30 + 60)])
    assert (np.abs(decoded[2::3] - clean[2::3]) < perimeters / 2).all()
    np.testing.assert_allclose(decoded[[0, 1, 3, 4, 6, 7]], clean[[0, 1, 3, 4, 6, 7]], atol=0.5)


def test_a_blend_of_two_scene_colours_belongs_to_neither():
    image = canvas(4, 4)
    for k, (a, b) in enumerate([(RED, WHITE), (GREEN, WHITE), (RED, GREEN), (GREEN, BACKGROUND)]):
        image[k, :] = ((np.array(a) + np.array(b)) // 2).astype(np.uint8)
    assert blob_features(image)[2::3].tolist() == [0.0, 0.0, 0.0]


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 40),
    st.integers(1, 60),
    st.integers(0, 80),
    st.integers(0, 100),
    st.sampled_from([0, 1, 2]),
)
def test_any_rectangle_matches_numpy_index_means(h, w, top, left, colour):
    image = canvas()
    image[top : top + h, left : left + w] = (RED, GREEN, WHITE)[colour]
    rows, cols = np.nonzero((image == (RED, GREEN, WHITE)[colour]).all(axis=2))
    got = blob_features(image)[3 * colour : 3 * colour + 3]
    np.testing.assert_allclose(got, [cols.mean(), rows.mean(), rows.size], rtol=1e-12)


def _moments_of_masks(image: np.ndarray) -> list[float]:
    """f1..f9 the way they were computed before the one-pass sums: one ``cv2.moments``
    per colour mask (the masks from ``colour_masks``, so only the sums are compared)."""
    out = []
    for mask in colour_masks(image).values():
        m = cv2.moments(mask.astype(np.uint8))
        centre = [(image.shape[1] - 1) / 2, (image.shape[0] - 1) / 2]
        out += [m["m10"] / m["m00"], m["m01"] / m["m00"], m["m00"]] if m["m00"] else [*centre, 0.0]
    return out


def _random_scenes(n: int, seed: int) -> list[tuple[tuple[float, float, float], tuple]]:
    rng = np.random.default_rng(seed)
    scenes = []
    for _ in range(n):
        pose = (rng.uniform(0.3, 2.7), rng.uniform(0.3, 2.1), rng.uniform(-np.pi, np.pi))
        if rng.random() < 0.5:  # half the balls near the robot: often cut by the image edge
            ball = (pose[0] + rng.uniform(-0.6, 0.6), pose[1] + rng.uniform(-0.6, 0.6))
        else:
            ball = (rng.uniform(0.2, 2.8), rng.uniform(0.2, 2.2))
        scenes.append((pose, tuple(np.clip(ball, 0.11, 2.29))))
    return scenes


def test_rendered_images_agree_with_inrange_and_moments():
    # the classic OpenCV recipe, on exact colours, as an independent implementation
    camera = make_camera(WorldConfig())
    for pose, ball in _random_scenes(10, seed=5):
        image = camera.render(pose, ball)
        expected = []
        for colour in (RED, GREEN, WHITE):
            m = cv2.moments(cv2.inRange(image, colour, colour), binaryImage=True)
            area = m["m00"]
            centre = [(image.shape[1] - 1) / 2, (image.shape[0] - 1) / 2]
            expected += [m["m10"] / area, m["m01"] / area, area] if area else [*centre, 0.0]
        np.testing.assert_allclose(blob_features(image), expected, rtol=1e-12)


@pytest.mark.parametrize("size", [(80, 60), (160, 120), (33, 17)])
def test_one_pass_sums_equal_the_moments_of_each_mask_exactly(size):
    # many rendered frames (ball in view, cut by the border, out of view), clean and
    # noisy: not one bit may differ from three cv2.moments calls
    width, height = size
    # the pinhole, so that some frames lose the ball (the panorama almost never does)
    pinhole = dataclasses.replace(PINHOLE_CAMERA, width_px=width, height_px=height)
    camera = make_camera(WorldConfig().replace(camera=pinhole))
    rng = np.random.default_rng(11)
    visible = 0
    for pose, ball in _random_scenes(300, seed=width):
        image = camera.render(pose, ball)
        np.testing.assert_array_equal(blob_features(image), _moments_of_masks(image))
        noise = rng.integers(-40, 41, size=image.shape)  # beyond the tolerance: mixed cells
        noisy = np.clip(image.astype(int) + noise, 0, 255).astype(np.uint8)
        np.testing.assert_array_equal(blob_features(noisy), _moments_of_masks(noisy))
        visible += blob_features(image)[2] > 0
    assert 50 < visible < 290  # both kinds of frame were there


def test_non_contiguous_views_are_accepted():
    image = make_camera(WorldConfig()).render((1.0, 1.2, 0.5), (2.0, 1.0))
    view = image[:, ::2]
    assert np.array_equal(blob_features(view), blob_features(np.ascontiguousarray(view)))


def test_feature_table_pairs_ids_names_and_values():
    table = feature_table(np.arange(9.0))
    assert table[0] == ("f1", "red x", 0.0)
    assert table[8] == ("f9", "white area", 8.0)
    with pytest.raises(ValueError, match="values"):
        feature_table([1.0, 2.0])


@pytest.mark.parametrize(
    "bad",
    [
        np.zeros((120, 160, 3)),  # float64
        np.zeros((120, 160), np.uint8),  # grey
        np.zeros((120, 160, 4), np.uint8),  # BGRA
        np.zeros((0, 160, 3), np.uint8),  # empty
        [[[0, 0, 255]]],  # a list
    ],
)
def test_bad_images_are_refused_naming_the_argument(bad):
    with pytest.raises(
        ValueError, match=r"image_bgr must be a uint8 BGR array of shape \(H, W, 3\)"
    ):
        blob_features(bad)


def test_colour_masks_are_the_pixels_blob_features_counts():
    image = make_camera(WorldConfig()).render((1.0, 1.2, 0.3), (1.8, 1.4))
    masks = colour_masks(image)
    assert set(masks) == {"red", "green", "white"}
    features = blob_features(image)
    for k, name in enumerate(("red", "green", "white")):
        ys, xs = np.nonzero(masks[name])
        assert features[3 * k + 2] == len(xs) > 0
        assert features[3 * k] == pytest.approx(xs.mean())
        assert features[3 * k + 1] == pytest.approx(ys.mean())
    assert not (masks["red"] & masks["green"]).any()


# --- the label image ---------------------------------------------------------------------


def test_each_region_is_painted_in_its_colour():
    assert dict(zip(REGIONS, REGION_COLOURS, strict=True)) == {
        "floor": GREEN, "wall": WHITE, "sky": BACKGROUND, "blue goal": BLUE,
        "yellow goal": YELLOW, "ball": RED,
    }  # fmt: skip
    labels = np.arange(6, dtype=np.uint8).reshape(2, 3)
    assert paint(labels).tolist() == [[list(REGION_COLOURS[3 * i + j]) for j in range(3)]
                                      for i in range(2)]  # fmt: skip
    assert not PALETTE.flags.writeable


@pytest.mark.parametrize("path", ["python", "compiled"])  # label_features' two paths
@settings(max_examples=60, deadline=None)
@given(
    st.integers(8, 70),
    st.integers(8, 70),
    st.integers(0, 2**32 - 1),
    st.floats(0.0, 1.0),
)
def test_label_features_are_blob_features_of_the_picture_bit_for_bit(path, h, w, seed, ball_share):
    rng = np.random.default_rng(seed)
    labels = rng.integers(0, 6, (h, w)).astype(np.uint8)
    labels[rng.random((h, w)) < ball_share] = REGIONS.index("ball")
    expected = blob_features(paint(labels))
    if path == "compiled":
        require_the_kernel()
    saved = features.kernel
    features.kernel = saved if path == "compiled" else None
    try:
        assert label_features(labels).tobytes() == expected.tobytes()
    finally:
        features.kernel = saved
    # by hand, for the ball: the mean column and row of its pixels, and their count
    v, u = np.nonzero(labels == REGIONS.index("ball"))
    if len(v):
        assert expected[:3].tolist() == [u.sum() / len(u), v.sum() / len(v), len(v)]


@pytest.mark.parametrize(
    "bad",
    [
        np.zeros((4, 4), np.int64),
        np.zeros((4, 4, 3), np.uint8),
        [[0, 1]],
        np.zeros((0, 4), np.uint8),
    ],
)
def test_bad_label_images_are_refused_naming_the_argument(bad):
    with pytest.raises(ValueError, match="labels must"):
        label_features(bad)
    if isinstance(bad, np.ndarray) and bad.size and bad.ndim != 2:
        with pytest.raises(ValueError, match="labels must"):
            paint(bad)
