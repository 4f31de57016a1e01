"""XML with line numbers (the standard library's expat): the robot description files that `import` reads.

`read_xml` returns the root `xml.etree.ElementTree.Element` of a file and a map from each element
to the line it starts on (`XmlTree.line`), so that a message can name ``file:line``. Bad input is
one `MechanismError` with the file and, where expat knows it, the line: a missing or unreadable file,
a file over `MAX_XML_BYTES`, text that is not well-formed XML. Entity declarations (a DTD) are
refused: a robot description needs none, and entity expansion is how XML files blow up.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from xml.parsers import expat

from ..errors import MechanismError

__all__ = ["XmlTree", "read_xml", "MAX_XML_BYTES"]

#: the largest description read (a URDF with inline visuals of a large robot is a few MB)
MAX_XML_BYTES = 50_000_000


@dataclass
class XmlTree:
    """The parsed file: ``root`` and the start line of every element."""

    file: str
    root: ET.Element
    lines: dict = field(default_factory=dict)  # id(element) -> line

    def line(self, el: ET.Element | None) -> int | None:
        return None if el is None else self.lines.get(id(el))

    def error(self, message: str, el: ET.Element | None = None) -> MechanismError:
        """Bad input at ``el`` (``file:line: message``)."""
        return MechanismError(message, file=self.file, line=self.line(el))


def read_xml(path: str | os.PathLike, what: str = "file") -> XmlTree:
    """Parse the XML file ``path`` (module docstring)."""
    file = str(path)
    try:
        size = os.path.getsize(path)
        if size > MAX_XML_BYTES:
            raise MechanismError(f"the {what} is larger than {MAX_XML_BYTES:,} bytes", file=file)
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        raise MechanismError("no such file", file=file) from None
    except IsADirectoryError:
        raise MechanismError(f"is a folder, not a {what}", file=file) from None
    except OSError as e:
        raise MechanismError(f"cannot read the file: {e.strerror or e}", file=file) from None
    return parse_xml(data, file)


def parse_xml(data: bytes | str, file: str = "<string>") -> XmlTree:
    """Parse XML text (see `read_xml`)."""
    builder = ET.TreeBuilder()
    parser = expat.ParserCreate()
    tree = XmlTree(file, ET.Element("empty"))
    stack: list[ET.Element] = []

    def start(tag, attrs):
        el = builder.start(tag, attrs)
        tree.lines[id(el)] = parser.CurrentLineNumber
        stack.append(el)

    def end(tag):
        builder.end(tag)
        stack.pop()

    def no_entities(*_args):
        raise MechanismError("XML entity declarations are not read (a robot description needs none)",
                             file=file, line=parser.CurrentLineNumber)

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = builder.data
    parser.EntityDeclHandler = no_entities
    try:
        parser.Parse(data, True)
    except expat.ExpatError as e:
        raise MechanismError(f"not well-formed XML: {expat.ErrorString(e.code)} (column {e.offset + 1})",
                             file=file, line=e.lineno) from None
    try:
        tree.root = builder.close()
    except (AssertionError, ET.ParseError):  # no element at all
        raise MechanismError("not an XML document: no element", file=file) from None
    return tree
