"""Parsing a URDF file (the standard library's XML with line numbers): links, joints, numbers, rotations.

`UrdfFile` checks the structure (a ``<robot>`` of named links and uniquely named joints, each joint
with a known type, a parent and a child link, every link the child of at most one joint) and refuses
a floating or planar joint at its line. Two slips of CAD exports are read past with a note (the
published Digit leg has both): a link defined twice is one link, a joint from a link to itself is
left out; `linkopt.io.urdf_import` builds the mechanism from it.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from .imported import JOINT_TYPES
from .messages import suggest
from .xml_source import XmlTree

__all__ = ["UrdfFile", "rpy_matrix", "vector_attribute", "number_attribute", "did_you_mean"]


def rpy_matrix(rpy) -> np.ndarray:
    """R = Rz(y) Ry(p) Rx(r) of URDF's ``rpy="r p y"``."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def vector_attribute(tree: XmlTree, el: ET.Element | None, attr: str, default, what: str) -> np.ndarray:
    if el is None or el.get(attr) is None:
        return np.array(default, dtype=float)
    parts = el.get(attr).split()
    try:
        v = np.array([float(x) for x in parts])
    except ValueError:
        v = None
    if v is None or v.shape != (3,) or not np.all(np.isfinite(v)):
        raise tree.error(f"{what}: expected three finite numbers in {attr}=\"...\", got {el.get(attr)!r}", el)
    return v


def number_attribute(tree: XmlTree, el: ET.Element, attr: str) -> float | None:
    text = el.get(attr)
    if text is None:
        return None
    try:
        x = float(text)
    except ValueError:
        x = math.nan
    if not math.isfinite(x):
        raise tree.error(f"<{el.tag}> {attr}: expected a finite number, got {text!r}", el)
    return x


class UrdfFile:
    """One URDF file being read."""

    def __init__(self, tree: XmlTree):
        self.tree = tree
        root = tree.root
        if root.tag != "robot":
            raise tree.error(f"not a URDF: the root element is <{root.tag}>, expected <robot>", root)
        self.links: dict[str, ET.Element] = {}
        self.notes: list[str] = []  # what was read past (a CAD export's slips), one line each
        for el in root.findall("link"):
            name = el.get("name")
            if not name:
                raise tree.error("<link> without a name", el)
            if name in self.links:  # an Onshape export names a frame link like its part: one link
                self.notes.append(f"link {name!r} is defined twice (lines {tree.line(self.links[name])} and "
                                  f"{tree.line(el)}): read as one link")
                continue
            self.links[name] = el
        self.joints: dict[str, ET.Element] = {}
        self.parent_of: dict[str, str] = {}  # child link -> joint name
        for el in root.findall("joint"):
            self._joint(el)

    def _joint(self, el: ET.Element) -> None:
        tree, name, kind = self.tree, el.get("name"), el.get("type")
        if not name:
            raise tree.error("<joint> without a name", el)
        if name in self.joints:
            raise tree.error(f"duplicate joint {name!r} (also line {tree.line(self.joints[name])})", el)
        known = sorted({k for s, k in JOINT_TYPES if s == "urdf"})
        if kind not in known:
            raise tree.error(f"joint {name!r}: unknown type {kind!r}; expected one of {', '.join(known)}", el)
        if JOINT_TYPES["urdf", kind] is None:
            raise tree.error(f"joint {name!r} is {kind}: linkopt imports linkages fixed to their ground, whose "
                             "joints are revolute, continuous, prismatic or fixed; remove the floating base "
                             "(or make it fixed) and import again", el)
        for tag in ("parent", "child"):
            sub = el.find(tag)
            link = None if sub is None else sub.get("link")
            if not link:
                raise tree.error(f"joint {name!r}: missing <{tag} link=\"...\"/>", el if sub is None else sub)
            if link not in self.links:
                raise tree.error(f"joint {name!r}: unknown {tag} link {link!r}{did_you_mean(link, self.links)}", sub)
        child = el.find("child").get("link")
        if child == el.find("parent").get("link"):
            self.notes.append(f"joint {name!r} (line {tree.line(el)}) joins link {child!r} to itself: left out")
            return
        if child in self.parent_of:
            raise tree.error(f"link {child!r} is the child of two joints ({self.parent_of[child]!r} and {name!r}); "
                             "a URDF is a tree: give the second as a loop closure in the closure file", el)
        self.joints[name] = el
        self.parent_of[child] = name

    def reach(self) -> tuple[str, list[str], list[str]]:
        """The root link (of the largest tree, if several), the links reached from it (parents first)
        and those not reached."""
        children: dict[str, list[str]] = {}
        for el in self.joints.values():
            children.setdefault(el.find("parent").get("link"), []).append(el.find("child").get("link"))
        roots = [n for n in self.links if n not in self.parent_of]
        if not roots:
            raise self.tree.error("no root link: every link is some joint's child (the joints form a cycle)",
                                  self.tree.root)

        def reach(r):
            seen, k = [r], 0
            while k < len(seen):
                seen.extend(children.get(seen[k], []))
                k += 1
            return seen

        root = max(roots, key=lambda r: len(reach(r)))
        order = reach(root)
        return root, order, [n for n in self.links if n not in set(order)]


def did_you_mean(word: str, options) -> str:
    """``; did you mean 'x'?`` or nothing."""
    hint = suggest(word, options)
    return f"; did you mean {hint!r}?" if hint else ""
