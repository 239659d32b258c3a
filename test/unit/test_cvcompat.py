"""The OpenCV compatibility module: on whatever OpenCV runs the tests, a ChArUco board is printed
and labelled as this package's convention says (top-left square black, marker ids row by row
from the top, corner id iy * nx + ix at (ix, iy) squares from corner 0), for boards with an odd
and an even number of square rows."""
import cv2
import numpy as np
import pytest

from atom_rviz_calibration import cvcompat
from atom_rviz_calibration.collect.labelling import detect_corners
from atom_rviz_calibration.demo import robot
from atom_rviz_calibration.demo.camera import CameraRenderer
from atom_rviz_calibration.errors import LabellingError
from atom_rviz_calibration.geometry import Pattern
from atom_rviz_calibration.geometry import transforms as tf

PX = 40    # pixels per square of the flat board images
PAD = 24   # white quiet zone around them, px


def charuco(nx, ny, dictionary="DICT_4X4_100", size=0.06):
    return Pattern({"pattern_type": "charuco", "dimension": {"x": nx, "y": ny}, "size": size,
                    "inner_size": 0.75 * size, "border_size": {"x": size + 0.02, "y": size + 0.02},
                    "dictionary": dictionary}, name=f"board_{nx}x{ny}")


# (nx, ny) inner corners: square rows ny + 1 odd (the demo's 11 x 8) and even (OpenCV's legacy change)
BOARDS = [(11, 8), (4, 3), (7, 5), (5, 4), (9, 7)]


def flat(pattern):
    img = cvcompat.charuco_board_image(pattern, PX)
    return cv2.copyMakeBorder(img, PAD, PAD, PAD, PAD, cv2.BORDER_CONSTANT, value=255)


def test_opencv_version_is_parsed():
    v = cvcompat.opencv_version()
    assert len(v) == 3 and all(isinstance(x, int) for x in v)
    assert v >= (4, 2, 0) and ".".join(map(str, v[:2])) in cv2.__version__


@pytest.mark.parametrize("nx,ny", BOARDS)
def test_board_image_squares_follow_the_convention(nx, ny):
    p = charuco(nx, ny)
    img = cvcompat.charuco_board_image(p, PX)
    assert img.shape == ((ny + 1) * PX, (nx + 1) * PX) and img.dtype == np.uint8
    # a pixel 2 px inside each square's top-left corner: inside the black squares, in the white
    # margin around the markers of the white squares
    j, i = np.mgrid[0:ny + 1, 0:nx + 1]
    samples = img[j * PX + 2, i * PX + 2]
    np.testing.assert_array_equal(samples < 128, (i + j) % 2 == 0)


@pytest.mark.parametrize("nx,ny", BOARDS)
def test_board_image_markers_follow_the_convention(nx, ny):
    """Marker k is found on the k-th white square, counted row by row from the top-left."""
    p = charuco(nx, ny)
    board = cvcompat.charuco_board(p)
    corners, ids = cvcompat.detect_markers(flat(p), board.dictionary)
    cells = [(i, j) for j in range(ny + 1) for i in range(nx + 1) if (i + j) % 2 == 1]
    assert ids is not None and sorted(ids.ravel().tolist()) == list(range(len(cells)))
    for quad, k in zip(corners, ids.ravel()):
        i, j = cells[k]
        centre = np.asarray(quad).reshape(4, 2).mean(axis=0)
        np.testing.assert_allclose(centre, [PAD + (i + 0.5) * PX - 0.5, PAD + (j + 0.5) * PX - 0.5], atol=1.0)
        first = np.asarray(quad).reshape(4, 2)[0]  # a marker's first corner is its top-left one
        assert first[0] < centre[0] and first[1] < centre[1]


@pytest.mark.parametrize("nx,ny", BOARDS)
@pytest.mark.parametrize("with_k", [False, True])
def test_flat_board_corners_have_the_convention_ids(nx, ny, with_k):
    """Every inner corner is found, corner id iy * nx + ix at ((ix + 1), (iy + 1)) squares from the
    image's top-left board corner: OpenCV's interpolation within 1.5 px (its sub-pixel step is biased
    by the markers; a square is 40 px), the labeller's refined corners within 0.05 px."""
    p = charuco(nx, ny)
    img = flat(p)
    K = np.array([[800.0, 0, img.shape[1] / 2], [0, 800.0, img.shape[0] / 2], [0, 0, 1]]) if with_k else None
    D = np.zeros(5) if with_k else None
    ids, pts = cvcompat.detect_charuco(img, p, K, D)
    assert sorted(ids.tolist()) == list(range(p.n_corners))
    iy, ix = np.divmod(ids, nx)
    want = np.column_stack([PAD + (ix + 1) * PX - 0.5, PAD + (iy + 1) * PX - 0.5])
    np.testing.assert_allclose(pts, want, atol=1.5)
    res = detect_corners(img, p, K, D)
    assert res["detected"] and [c["id"] for c in res["idxs"]] == list(range(p.n_corners))
    xy = np.array([[c["x"], c["y"]] for c in res["idxs"]])
    iy, ix = np.divmod(np.arange(p.n_corners), nx)
    np.testing.assert_allclose(xy, np.column_stack([PAD + (ix + 1) * PX - 0.5, PAD + (iy + 1) * PX - 0.5]), atol=0.05)


@pytest.mark.parametrize("nx,ny", [(11, 8), (7, 5), (8, 7)])
@pytest.mark.parametrize("roll", [0.0, np.pi, 0.7])
def test_rendered_board_is_labelled_at_its_projections(nx, ny, roll):
    """The labeller (markers, interpolation, sub-pixel refinement) on a rendered view, also upside
    down: every id lands on its own corner's projection (well under a square, 0.5 px here)."""
    K, D, W, H = robot.camera_matrix("hand_camera")
    size = 0.9 / max(nx, 2 * ny)
    p = charuco(nx, ny, size=size)
    r = CameraRenderer(K, D, W, H, p)
    T = tf.matrix_from_rotvec_trans([0.25, -0.15, roll], [0.0, 0.0, 0.95])
    centre = np.array([(nx - 1) * size / 2, (ny - 1) * size / 2, 0.0])
    T[:3, 3] -= T[:3, :3] @ centre
    res = detect_corners(r.render(T, noise=0.0), p, K, D)
    assert res["detected"]
    uv, ok = r.exact_corners(T)
    ids = np.array([c["id"] for c in res["idxs"]])
    xy = np.array([[c["x"], c["y"]] for c in res["idxs"]])
    assert np.all(ok[ids]) and len(ids) >= 0.8 * p.n_corners
    err = np.linalg.norm(xy - uv[ids], axis=1)
    assert err.max() < 0.5, (roll, err.max())


def test_corner_ids_cover_the_pattern_once():
    for nx, ny in BOARDS:
        board = cvcompat.charuco_board(charuco(nx, ny))
        mine = board.corner_ids[board.corner_ids >= 0]
        assert sorted(mine.tolist()) == list(range(nx * ny))
        assert board.rows in (ny + 1, ny + 2)


def test_boards_are_built_once_per_geometry():
    a, b = charuco(4, 3), charuco(4, 3)
    assert cvcompat.charuco_board(a) is cvcompat.charuco_board(b)
    assert cvcompat.charuco_board(a) is not cvcompat.charuco_board(charuco(4, 3, "DICT_5X5_100"))


def test_no_markers_gives_nothing():
    p = charuco(4, 3)
    ids, pts = cvcompat.detect_charuco(np.full((200, 300), 200, np.uint8), p)
    assert ids.shape == (0,) and pts.shape == (0, 2)


def test_dictionaries_by_name_and_bad_names():
    d = cvcompat.aruco_dictionary("DICT_5X5_250")
    assert cvcompat.aruco_dictionary("5x5_250") is not None and d is not None
    for bad in ("DICT_9X9_1", "DICT___class__", "version"):
        with pytest.raises(LabellingError, match="unknown ArUco dictionary"):
            cvcompat.aruco_dictionary(bad)


def test_an_opencv_without_aruco_says_what_to_install(monkeypatch):
    monkeypatch.setattr(cvcompat, "ARUCO", None)
    with pytest.raises(LabellingError, match="aruco module.*opencv-contrib-python"):
        cvcompat.aruco_dictionary("DICT_4X4_50")
    with pytest.raises(LabellingError, match="aruco module"):
        cvcompat.CharucoBoard(charuco(4, 3))
