"""Every OpenCV call whose API or behaviour differs between OpenCV versions (4.2 to 5.x).

ArUco dictionaries, ChArUco boards, marker detection, ChArUco corner interpolation and board
images go through this module; the rest of the package never touches ``cv2.aruco``. Chessboard
calls (``findChessboardCorners``, ``cornerSubPix``, ...) are stable and stay where they are used.

The ChArUco board of this package (the printed face seen from the front, image axes: x to the
right, y down), for a pattern of ``nx x ny`` inner corners and square side ``size``:

- ``nx + 1`` columns by ``ny + 1`` rows of squares; square (column ``i``, row ``j``) is black when
  ``i + j`` is even: the top-left square is black, whatever the number of rows;
- one ArUco marker (side ``inner_size``, one-bit black border, from the pattern's ``dictionary``)
  centred on every white square; marker ids 0, 1, 2, ... go row by row from the top row, left to
  right;
- inner corner ``(ix, iy)`` is the corner the black square (``ix``, ``iy``) shares with the black
  square (``ix + 1``, ``iy + 1``); its id is ``iy * nx + ix`` and it sits at
  ``(ix * size, iy * size, 0)`` in the pattern frame (corner 0, at the bottom-right of the top-left
  square, is the origin; x along a row, y down the columns, z into the board).

OpenCV 4.6 and later (4.8+: ``setLegacyPattern(False)``, the default) print and number exactly this
board. OpenCV 4.5 and older number the corners from the bottom row up and, for an even number of
square rows, print a white top-left square (OpenCV's "legacy pattern"). There this module builds
the board with one more row of squares when needed (its top ``ny + 1`` rows are this package's
board, same marker ids), crops the extra row from board images and renumbers the interpolated
corners, so the same physical board gives the same ids and positions on every version.

Pure Python; never imports rospy.
"""
import cv2
import numpy as np

from .errors import LabellingError

ARUCO = getattr(cv2, "aruco", None)
# OpenCV 4.7 replaced the free functions (CharucoBoard_create, detectMarkers, interpolateCornersCharuco)
# by classes (CharucoBoard, ArucoDetector, CharucoDetector).
NEW_ARUCO_API = ARUCO is not None and not hasattr(ARUCO, "CharucoBoard_create")


def opencv_version():
    """OpenCV's version as ``(major, minor, patch)`` ints, e.g. ``(4, 6, 0)``."""
    parts = [int("".join(ch for ch in p if ch.isdigit()) or 0) for p in cv2.__version__.split(".")[:3]]
    return tuple(parts + [0] * (3 - len(parts)))


def _need_aruco():
    if ARUCO is None:
        raise LabellingError(
            f"ChArUco boards need OpenCV's aruco module, which this OpenCV ({cv2.__version__}) lacks: "
            "install Debian/Ubuntu's python3-opencv, opencv-contrib-python(-headless), or "
            "opencv-python(-headless) 4.7 or newer")


def aruco_dictionary(name):
    """OpenCV's predefined ArUco dictionary called ``name`` (e.g. ``"DICT_4X4_100"``; ``DICT_`` optional)."""
    _need_aruco()
    key = str(name or "DICT_4X4_100").upper()
    if not key.startswith("DICT_"):
        key = "DICT_" + key
    if not isinstance(getattr(ARUCO, key, None), int):
        raise LabellingError(f"unknown ArUco dictionary {name!r}: expected one of cv2.aruco.DICT_*")
    if hasattr(ARUCO, "Dictionary_get"):  # OpenCV <= 4.6
        return ARUCO.Dictionary_get(getattr(ARUCO, key))
    return ARUCO.getPredefinedDictionary(getattr(ARUCO, key))


def _opencv_board(columns, rows, size, marker, dictionary):
    if NEW_ARUCO_API:
        board = ARUCO.CharucoBoard((columns, rows), size, marker, dictionary)
        if hasattr(board, "setLegacyPattern"):  # OpenCV >= 4.8
            board.setLegacyPattern(False)
        return board
    return ARUCO.CharucoBoard_create(columns, rows, size, marker, dictionary)


def _board_arrays(board):
    """(marker object corners (m, 4, 3), marker ids (m,), chessboard corners (k, 3)) of an OpenCV board."""
    if NEW_ARUCO_API:
        return (np.asarray(board.getObjPoints(), dtype=float), np.asarray(board.getIds()).ravel(),
                np.asarray(board.getChessboardCorners(), dtype=float))
    return (np.asarray(board.objPoints, dtype=float), np.asarray(board.ids).ravel(),
            np.asarray(board.chessboardCorners, dtype=float))


def _printed_layout(board, columns, rows, size):
    """Where OpenCV puts each marker in print, and whether its board frame has y pointing up.

    Returns ``(y_up, cells)``: cells (m, 2) int, the (column, row-from-top) square of marker k.
    """
    obj, ids, _ = _board_arrays(board)
    centres = obj[np.argsort(ids)].mean(axis=1)[:, :2]
    y_up = centres[0, 1] > rows * size / 2.0  # marker 0 is printed in the top row
    col = np.floor(centres[:, 0] / size).astype(int)
    row = np.floor(centres[:, 1] / size).astype(int)
    return y_up, np.column_stack([col, rows - 1 - row if y_up else row])


def _convention_cells(columns, rows):
    """This package's marker squares (column, row) in id order: the white squares, row-major."""
    return np.array([(i, j) for j in range(rows) for i in range(columns) if (i + j) % 2 == 1]).reshape(-1, 2)


class CharucoBoard:
    """OpenCV's ChArUco board for a pattern, laid out as this package's board on every OpenCV version.

    Parameters
    ----------
    pattern : atom_rviz_calibration.geometry.patterns.Pattern
        A ``charuco`` pattern (``nx``, ``ny`` inner corners, ``size``, ``inner_size`` m, ``dictionary``).

    Attributes
    ----------
    board : cv2.aruco.CharucoBoard
        OpenCV's board (``rows`` rows of squares: one more than the pattern's when OpenCV's own
        layout differs; the extra row is below the pattern's last row).
    dictionary : cv2.aruco.Dictionary
    rows : int
        Square rows of ``board``.
    corner_ids : ndarray, shape (k,), int
        This package's corner id of OpenCV's chessboard corner i (-1: in the extra row).
    """

    def __init__(self, pattern):
        _need_aruco()
        self.pattern = pattern
        self.columns, self.pattern_rows = pattern.nx + 1, pattern.ny + 1
        self.dictionary = aruco_dictionary(pattern.dictionary)
        size, marker = pattern.size, float(pattern.inner_size or 0.75 * pattern.size)
        want = _convention_cells(self.columns, self.pattern_rows)
        for rows in (self.pattern_rows, self.pattern_rows + 1):
            board = _opencv_board(self.columns, rows, size, marker, self.dictionary)
            y_up, cells = _printed_layout(board, self.columns, rows, size)
            if len(cells) >= len(want) and np.array_equal(cells[:len(want)], want):
                break
        else:
            raise LabellingError(f"pattern {pattern.name}: OpenCV {cv2.__version__} lays out ChArUco boards in a "
                                 "way this package does not know (top-left square black, markers row by row)")
        self.board, self.rows, self.y_up = board, rows, y_up
        corners = _board_arrays(board)[2]
        ix = np.rint(corners[:, 0] / size).astype(int) - 1
        iy = (rows - 1 - np.rint(corners[:, 1] / size).astype(int)) if y_up else np.rint(corners[:, 1] / size).astype(int) - 1
        inside = (ix >= 0) & (ix < pattern.nx) & (iy >= 0) & (iy < pattern.ny)
        self.corner_ids = np.where(inside, iy * pattern.nx + ix, -1)

    def image(self, px_per_square, border_bits=1):
        """The printed squares, shape ((ny + 1) * px, (nx + 1) * px), uint8, no margin."""
        sq = int(px_per_square)
        out = (self.columns * sq, self.rows * sq)
        if NEW_ARUCO_API:
            img = self.board.generateImage(out, marginSize=0, borderBits=border_bits)
        else:
            img = self.board.draw(out, marginSize=0, borderBits=border_bits)
        return img if self.rows == self.pattern_rows else np.ascontiguousarray(img[:self.pattern_rows * sq])

    def interpolate(self, grey, marker_corners, marker_ids, K=None, D=None, min_markers=1):
        """ChArUco corners from detected markers (OpenCV's interpolation and sub-pixel refinement).

        Parameters
        ----------
        grey : ndarray, shape (h, w), uint8
        marker_corners, marker_ids
            As returned by :func:`detect_markers`.
        K : ndarray, shape (3, 3), optional
            Camera matrix: interpolate through the board's pose instead of local homographies.
        D : ndarray, shape (k,), optional
            Distortion coefficients (zeros when K is given without them).
        min_markers : int
            A corner needs this many of its neighbouring markers detected.

        Returns
        -------
        ids : ndarray, shape (n,), int
            This package's corner ids (corners outside the pattern dropped).
        pts : ndarray, shape (n, 2), float32
            Pixel positions.
        """
        kw = {}
        if K is not None:
            kw = {"cameraMatrix": np.asarray(K, dtype=float),
                  "distCoeffs": np.asarray(D if D is not None else np.zeros(5), dtype=float)}
        if NEW_ARUCO_API:
            # OpenCV 4.7.0 crashes when CharucoDetector is given its parameters in the constructor, and
            # asserts marker ids of shape (1, m): set them afterwards, pass the ids as one row.
            detector = ARUCO.CharucoDetector(self.board)
            params = detector.getCharucoParameters()
            params.minMarkers = int(min_markers)
            for key, value in kw.items():
                setattr(params, key, value)
            detector.setCharucoParameters(params)
            ch_pts, ch_ids, _, _ = detector.detectBoard(grey, markerCorners=marker_corners,
                                                        markerIds=np.asarray(marker_ids).reshape(1, -1))
        else:
            n, ch_pts, ch_ids = ARUCO.interpolateCornersCharuco(marker_corners, marker_ids, grey, self.board,
                                                               minMarkers=min_markers, **kw)
            if n is None or not n:
                ch_ids = None
        if ch_ids is None or ch_pts is None or len(ch_ids) == 0:
            return np.zeros(0, dtype=int), np.zeros((0, 2), dtype=np.float32)
        ids = self.corner_ids[ch_ids.ravel().astype(int)]
        keep = ids >= 0
        return ids[keep], ch_pts.reshape(-1, 2)[keep]


_BOARDS = {}


def charuco_board(pattern):
    """The :class:`CharucoBoard` of a ``charuco`` pattern (built once per board geometry and dictionary)."""
    key = (pattern.nx, pattern.ny, float(pattern.size), pattern.inner_size, pattern.dictionary)
    board = _BOARDS.get(key)
    if board is None:
        if len(_BOARDS) >= 32:
            _BOARDS.clear()
        board = _BOARDS[key] = CharucoBoard(pattern)
    return board


def detect_markers(grey, dictionary):
    """ArUco markers in a grey image, without OpenCV's corner refinement.

    Returns
    -------
    corners : sequence of ndarray, each shape (1, 4, 2), float32, pixels (marker corners clockwise)
    ids : ndarray, shape (m, 1), int32, or None when no marker is found
    """
    _need_aruco()
    if NEW_ARUCO_API:
        params = ARUCO.DetectorParameters()
        params.cornerRefinementMethod = ARUCO.CORNER_REFINE_NONE
        corners, ids, _rej = ARUCO.ArucoDetector(dictionary, params).detectMarkers(grey)
    else:
        params = ARUCO.DetectorParameters_create()
        params.cornerRefinementMethod = ARUCO.CORNER_REFINE_NONE
        corners, ids, _rej = ARUCO.detectMarkers(grey, dictionary, parameters=params)
    return corners, ids


def detect_charuco(grey, pattern, K=None, D=None, min_markers=1):
    """A ChArUco pattern's corners in a grey image: markers, then interpolated corners.

    Returns ``(ids (n,) int, pts (n, 2) float32)`` in this package's corner ids (both empty when no
    marker or corner is found); see :meth:`CharucoBoard.interpolate`.
    """
    board = charuco_board(pattern)
    corners, ids = detect_markers(grey, board.dictionary)
    if ids is None or len(ids) == 0:
        return np.zeros(0, dtype=int), np.zeros((0, 2), dtype=np.float32)
    return board.interpolate(grey, corners, ids, K, D, min_markers)


def charuco_board_image(pattern, px_per_square, border_bits=1):
    """The printed squares of a ChArUco pattern, shape ((ny + 1) * px, (nx + 1) * px), uint8."""
    return charuco_board(pattern).image(px_per_square, border_bits)
