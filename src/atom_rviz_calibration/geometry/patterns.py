"""Calibration pattern geometry (chessboard / ChArUco) in the pattern's own frame.

The pattern frame (ATOM's convention): origin at the first inner corner (id 0), x along the
``dimension.x`` corners, y along the ``dimension.y`` corners, z = x cross y. A camera that sees
the printed face with ids increasing rightwards and downwards sees z pointing away from it. Corner ``id = iy * nx + ix`` sits at
``(ix * size, iy * size, 0)``; this is also OpenCV's ChArUco corner id order.

The physical board extends ``border_size`` beyond the outer corners: x in
``[-border.x, (nx - 1) * size + border.x]``, y likewise.
"""
import numpy as np


class Pattern:
    """Geometry of one calibration pattern.

    Parameters
    ----------
    cfg : dict
        A normalised pattern entry of the config (``calibration_patterns.<name>``): keys
        ``pattern_type``, ``dimension {x, y}`` (inner corners), ``size`` (m), ``inner_size``
        (m, ChArUco marker side), ``border_size {x, y}`` (m), ``dictionary``.
    """

    def __init__(self, cfg, name="pattern"):
        self.name = name
        self.type = cfg["pattern_type"]
        self.nx, self.ny = int(cfg["dimension"]["x"]), int(cfg["dimension"]["y"])
        self.size = float(cfg["size"])
        self.inner_size = cfg.get("inner_size")
        border = cfg.get("border_size", 0.0)
        if not isinstance(border, dict):
            border = {"x": border, "y": border}
        self.border = (float(border["x"]), float(border["y"]))
        self.dictionary = cfg.get("dictionary")

    @property
    def n_corners(self):
        """Number of inner corners."""
        return self.nx * self.ny

    @property
    def corners(self):
        """Inner corners in the pattern frame, shape (n_corners, 3), metres, row ``id``."""
        iy, ix = np.divmod(np.arange(self.n_corners), self.nx)
        return np.column_stack([ix * self.size, iy * self.size, np.zeros(self.n_corners)])

    @property
    def extent(self):
        """Physical board limits ``(xmin, xmax, ymin, ymax)`` in the pattern frame, metres."""
        bx, by = self.border
        return (-bx, (self.nx - 1) * self.size + bx, -by, (self.ny - 1) * self.size + by)

    @property
    def outline(self):
        """The board's four physical corners, shape (4, 3), counter-clockwise from (xmin, ymin)."""
        x0, x1, y0, y1 = self.extent
        return np.array([[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]])

    def limit_points(self, step=0.01):
        """Points sampled along the board's physical border, shape (m, 3), spacing <= ``step`` m."""
        pts = []
        outline = self.outline
        for a, b in zip(outline, np.roll(outline, -1, axis=0)):
            n = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1)
            s = np.arange(n)[:, None] / n
            pts.append(a + s * (b - a))
        return np.vstack(pts)

    def contains(self, points_xy, margin=0.0):
        """Boolean mask, shape (n,): which pattern-frame points (n, >=2) lie on the board."""
        x0, x1, y0, y1 = self.extent
        p = np.asarray(points_xy)
        return ((p[:, 0] >= x0 - margin) & (p[:, 0] <= x1 + margin)
                & (p[:, 1] >= y0 - margin) & (p[:, 1] <= y1 + margin))

    def to_json(self):
        """The dataset's ``patterns.<name>`` entry."""
        return {
            "corners": [{"id": int(i), "x": float(c[0]), "y": float(c[1]), "z": 0.0}
                        for i, c in enumerate(self.corners)],
            "frame": {"border": [{"x": float(p[0]), "y": float(p[1]), "z": 0.0} for p in self.outline]},
            "type": self.type, "size": self.size, "dimension": {"x": self.nx, "y": self.ny},
        }
