"""URDF kinematics: parse a robot description, walk its TF tree, edit joint origins.

Pure Python (xml.etree + numpy); never imports rospy. Xacro files are expanded with the
``xacro`` Python module (installed in the venv from PyPI).
"""
import os
import re
import xml.etree.ElementTree as ET

import numpy as np

from ..errors import UrdfError
from .transforms import (concat, invert, matrix_from_rotvec, matrix_from_xyz_rpy, transform,
                         xyz_rpy_from_matrix)

MOVING_TYPES = ("revolute", "continuous", "prismatic")


class Joint:
    """One URDF joint.

    Attributes
    ----------
    name, type, parent, child : str
    origin : ndarray, shape (4, 4)
        ``T_parent_child`` at joint position zero.
    axis : ndarray, shape (3,)
        Unit axis in the child frame (URDF convention).
    """

    def __init__(self, name, jtype, parent, child, origin, axis):
        self.name, self.type, self.parent, self.child = name, jtype, parent, child
        self.origin = origin
        self.axis = axis

    def transform(self, position=0.0):
        """``T_parent_child`` (4, 4) at joint ``position`` (radians or metres)."""
        if self.type in ("revolute", "continuous"):
            return self.origin @ transform(matrix_from_rotvec(self.axis * position))
        if self.type == "prismatic":
            return self.origin @ transform(t=self.axis * position)
        return self.origin

    def __repr__(self):
        return f"Joint({self.name!r}, {self.type}, {self.parent} -> {self.child})"


def _floats(text, n, what):
    try:
        vals = [float(v) for v in (text or "").split()]
    except ValueError:
        vals = []
    if len(vals) != n:
        raise UrdfError(f"{what}: expected {n} numbers, got {text!r}")
    return np.array(vals)


def expand_xacro(path, mappings=None):
    """Expand a xacro file to URDF XML text.

    Raises
    ------
    UrdfError
        If the ``xacro`` module is missing or the file does not expand.
    """
    try:
        import xacro  # noqa: PLC0415 (optional dependency)
    except ImportError as exc:
        raise UrdfError(f"{path}: is a xacro file but the 'xacro' Python module is not installed "
                        "(pip install xacro, or run tools/setup.sh)") from exc
    try:
        doc = xacro.process_file(path, mappings=mappings or {})
        return doc.toxml()
    except Exception as exc:  # xacro raises many types; name the file
        raise UrdfError(f"{path}: xacro expansion failed: {exc}") from exc


class Robot:
    """A parsed URDF: links, joints and the tree between them."""

    def __init__(self, xml_text, source="<string>"):
        self.source = source
        try:
            root = ET.fromstring(xml_text)
        except ET.ParseError as exc:
            raise UrdfError(f"{source}: not valid XML: {exc}") from exc
        if root.tag != "robot":
            raise UrdfError(f"{source}: root element is <{root.tag}>, expected <robot>")
        self.name = root.get("name", "")
        self.links = [el.get("name") for el in root.findall("link")]
        self.joints = {}
        for el in root.findall("joint"):
            name = el.get("name")
            where = f"{source}: joint '{name}'"
            parent, child = el.find("parent"), el.find("child")
            if parent is None or child is None:
                raise UrdfError(f"{where}: needs <parent link=...> and <child link=...>")
            origin_el = el.find("origin")
            xyz = _floats(origin_el.get("xyz", "0 0 0"), 3, f"{where} origin xyz") if origin_el is not None else np.zeros(3)
            rpy = _floats(origin_el.get("rpy", "0 0 0"), 3, f"{where} origin rpy") if origin_el is not None else np.zeros(3)
            axis_el = el.find("axis")
            axis = _floats(axis_el.get("xyz"), 3, f"{where} axis") if axis_el is not None else np.array([1.0, 0, 0])
            axis = axis / max(np.linalg.norm(axis), 1e-12)
            self.joints[name] = Joint(name, el.get("type", "fixed"), parent.get("link"), child.get("link"),
                                      matrix_from_xyz_rpy(xyz, rpy), axis)
        self._joint_by_child = {j.child: j for j in self.joints.values()}
        for link in {j.parent for j in self.joints.values()} | set(self._joint_by_child):
            if link not in self.links:
                self.links.append(link)

    @classmethod
    def from_file(cls, path):
        """Parse a ``.urdf`` or ``.xacro`` file (the latter expanded with xacro)."""
        path = os.path.expanduser(path)
        if not os.path.isfile(path):
            raise UrdfError(f"robot description '{path}' does not exist")
        if path.endswith(".xacro"):
            return cls(expand_xacro(path), source=path)
        with open(path, encoding="utf-8") as f:
            return cls(f.read(), source=path)

    # --- the tree -------------------------------------------------------------------------
    def parent_joint(self, link):
        """The joint whose child is ``link`` (None for the root)."""
        return self._joint_by_child.get(link)

    def joint_between(self, parent, child):
        """The joint ``parent -> child``; UrdfError if they are not directly joined."""
        j = self._joint_by_child.get(child)
        if j is None or j.parent != parent:
            raise UrdfError(f"{self.source}: no joint joins '{parent}' to '{child}'")
        return j

    def _require(self, link):
        if link not in self.links:
            raise UrdfError(f"{self.source}: link '{link}' is not in the robot description")

    def path_to_root(self, link):
        """Joints from ``link`` up to the root, child-most first."""
        self._require(link)
        joints, seen = [], set()
        while link in self._joint_by_child:
            j = self._joint_by_child[link]
            if j.name in seen:
                raise UrdfError(f"{self.source}: the joint tree has a loop at '{link}'")
            seen.add(j.name)
            joints.append(j)
            link = j.parent
        return joints

    def chain(self, from_link, to_link):
        """Joints from ``from_link`` down to ``to_link``, in order (``from_link`` must be an ancestor).

        Raises
        ------
        UrdfError
            If either link is unknown or ``from_link`` is not an ancestor of ``to_link``.
        """
        self._require(from_link)
        joints = []
        for j in self.path_to_root(to_link):
            if j.child == from_link:
                break
            joints.append(j)
        else:
            if from_link != (joints[-1].parent if joints else to_link):
                raise UrdfError(f"{self.source}: '{from_link}' is not an ancestor of '{to_link}' in the TF tree")
        return list(reversed(joints))

    def fk(self, from_link, to_link, positions=None):
        """``T_from_to`` (4, 4) for joint ``positions`` ({name: value}, missing = 0).

        Works between any two links of the tree (through their common root).
        """
        positions = positions or {}

        def to_root(link):
            T = np.eye(4)
            for j in self.path_to_root(link):
                T = j.transform(positions.get(j.name, 0.0)) @ T
            return T

        return concat(invert(to_root(from_link)), to_root(to_link))

    def moving_joints(self):
        """Names of the joints that move (revolute, continuous, prismatic)."""
        return [j.name for j in self.joints.values() if j.type in MOVING_TYPES]

    # --- editing --------------------------------------------------------------------------
    def set_joint_origin(self, name, T):
        """Replace joint ``name``'s origin by ``T`` (4, 4)."""
        if name not in self.joints:
            raise UrdfError(f"{self.source}: no joint named '{name}'")
        self.joints[name].origin = np.array(T, dtype=float)


def _fmt(vals):
    return " ".join(f"{v:.9g}" for v in vals)


_JOINT_RE = r'<joint\b[^>]*\bname\s*=\s*["\']{name}["\'][^>]*>(.*?)</joint\s*>'
_ORIGIN_RE = re.compile(r"<origin\b[^>]*?/?>", re.S)


def update_joint_origins_text(text, origins, source="<string>"):
    """Rewrite the ``<origin>`` of some joints in URDF/xacro text, leaving every other byte as is.

    Parameters
    ----------
    text : str
        The URDF or xacro source.
    origins : dict[str, ndarray (4, 4)]
        New ``T_parent_child`` per joint name.

    Raises
    ------
    UrdfError
        If a joint is not written literally in ``text`` (e.g. it comes from a xacro macro).
    """
    for name, T in origins.items():
        m = re.search(_JOINT_RE.format(name=re.escape(name)), text, re.S)
        if m is None:
            raise UrdfError(f"{source}: joint '{name}' is not written literally in this file "
                            "(it may come from a xacro macro); cannot edit its origin in place")
        xyz, rpy = xyz_rpy_from_matrix(T)
        new_origin = f'<origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/>'
        body = m.group(1)
        om = _ORIGIN_RE.search(body)
        if om is None:
            new_body = "\n    " + new_origin + body
        else:
            new_body = body[:om.start()] + new_origin + body[om.end():]
        text = text[:m.start(1)] + new_body + text[m.end(1):]
    return text
