"""YAML with line numbers: the only place that builds documents from YAML text.

`read_yaml` returns plain data whose mappings (`YamlMap`) and lists (`YamlSeq`) also
record the line of every key and item, rejects duplicate keys, and turns every
YAML failure into one `MechanismError` with the file and line.

Limits, so that no file makes linkopt work or allocate without bound:

- the text is at most `MAX_TEXT_CHARS` characters (1,000,000; `MAX_FILE_BYTES` for a file
  on disk, checked before it is read whole);
- YAML aliases may add at most `MAX_ALIAS_NODES` (100,000) nodes to those written in the
  file: the document, with every alias expanded, has at most that many nodes more than
  the file has (a "billion laughs" file is refused before anything is built);
- a non-printable character (a control character other than tab and line breaks) is
  refused with its line.
"""

from __future__ import annotations

import os

import yaml

from ..errors import MechanismError
from .messages import describe, join_path, short_repr

__all__ = [
    "YamlMap",
    "YamlSeq",
    "MAX_FILE_BYTES",
    "MAX_TEXT_CHARS",
    "MAX_ALIAS_NODES",
    "read_text_file",
    "read_yaml",
    "key_line",
]

MAX_FILE_BYTES = 1_000_000  # a mechanism or configuration file, on disk
MAX_TEXT_CHARS = 1_000_000  # the text given to `read_yaml`
MAX_ALIAS_NODES = 100_000  # nodes that aliases may add to those written in the file


class YamlMap(dict):
    line: int = 0
    key_lines: dict


class YamlSeq(list):
    line: int = 0
    item_lines: list


class _Loader(yaml.SafeLoader):
    """SafeLoader that records line numbers and rejects duplicate keys.

    ``path`` is the YAML path of the node being built, for error messages.
    """

    def __init__(self, stream, file: str):
        super().__init__(stream)
        self.name = file
        self.path: list = []

    def error(self, message: str, node: yaml.Node, sub=None) -> MechanismError:
        path = ""
        for k in self.path + ([] if sub is None else [sub]):
            path = join_path(path, k)
        return MechanismError(message, file=self.name, path=path, line=node.start_mark.line + 1)

    def construct_child(self, key, node: yaml.Node):
        self.path.append(key)
        try:
            return self.construct_object(node, deep=True)
        finally:
            self.path.pop()


_MERGE_TAG = "tag:yaml.org,2002:merge"
_INT_DIGITS = 4300  # Python's int() converts at most this many digits (sys.get_int_max_str_digits)


def _construct_mapping(loader: _Loader, node: yaml.MappingNode):
    """A `YamlMap`: a key given twice is refused, except that a key written in the mapping overrides one
    it merges in (``<<: *anchor``), as YAML's merge keys mean (of several merged mappings, the first
    listed wins: `flatten_mapping` puts it later)."""
    out = YamlMap()
    out.line = node.start_mark.line + 1
    out.key_lines = {}
    own = {id(k) for k, _ in node.value if k.tag != _MERGE_TAG}
    loader.flatten_mapping(node)  # the merged pairs first, then the mapping's own: the later wins
    written: set = set()
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, (str, int, float, bool)):
            raise loader.error(f"mapping keys must be plain names, got {describe(key)}", key_node)
        mine = id(key_node) in own
        if mine and key in written:
            raise loader.error(f"duplicate key {short_repr(key, 80)} (first given on line {out.key_lines[key]})", key_node,
                               str(key))
        if mine:
            written.add(key)
        out.key_lines[key] = key_node.start_mark.line + 1
        out[key] = loader.construct_child(str(key), value_node)
    return out


def _construct_sequence(loader: _Loader, node: yaml.SequenceNode):
    out = YamlSeq(loader.construct_child(i, c) for i, c in enumerate(node.value))
    out.line = node.start_mark.line + 1
    out.item_lines = [c.start_mark.line + 1 for c in node.value]
    return out


def _construct_int(loader: _Loader, node: yaml.ScalarNode):
    try:
        return yaml.constructor.SafeConstructor.construct_yaml_int(loader, node)
    except ValueError:
        digits = sum(c.isdigit() for c in str(node.value))
        if digits <= _INT_DIGITS:
            raise  # not a number at all (``!!int 12x``): read_yaml's message
        raise loader.error(f"a whole number of {digits} digits is too large to use", node) from None


def _construct_timestamp(loader: _Loader, node: yaml.ScalarNode) -> str:
    """A date or time (YAML 1.1 reads ``2021-02-30`` so) is kept as the text written: no value of a
    mechanism or configuration file is a date, and a name may look like one."""
    return loader.construct_scalar(node)


_Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
_Loader.add_constructor("tag:yaml.org,2002:timestamp", _construct_timestamp)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def read_text_file(path: str | os.PathLike, what: str = "the file") -> str:
    """The UTF-8 text of ``path``, refused (`MechanismError`) beyond `MAX_FILE_BYTES`
    without reading more than that; other failures are the caller's (OSError, UnicodeDecodeError)."""
    with open(path, "rb") as f:
        data = f.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise MechanismError(f"{what} is larger than {MAX_FILE_BYTES:,} bytes; a mechanism or configuration "
                             "file is a few kilobytes (is this the right file?)", file=str(path))
    return data.decode("utf-8")


def read_yaml(text: str, file: str):
    if len(text) > MAX_TEXT_CHARS:
        raise MechanismError(f"the text is longer than {MAX_TEXT_CHARS:,} characters; a mechanism or "
                             "configuration file is a few kilobytes (is this the right file?)", file=file)
    loader = None
    try:
        loader = _Loader(text, file)
        node = loader.get_single_node()
        if node is None:
            return None
        _check_expansion(node, file)
        return loader.construct_document(node)
    except MechanismError:
        raise
    except yaml.reader.ReaderError as e:
        raise _reader_error(e, text, file) from None
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        raise MechanismError(
            f"not valid YAML: {_one_line(e.problem or e.context)}", file=file,
            line=(mark.line + 1) if mark else None) from None
    except yaml.YAMLError as e:
        raise MechanismError(f"not valid YAML: {_one_line(e)}", file=file) from None
    except RecursionError:
        raise MechanismError("not valid YAML: nested too deeply", file=file) from None
    except ValueError as e:  # a scalar YAML cannot convert, e.g. the date 2021-02-30
        raise MechanismError(f"not valid YAML: {_one_line(e)}", file=file) from None
    finally:
        if loader is not None:
            loader.dispose()


def _one_line(v) -> str:
    s = " ".join(str(v).split())
    return s if len(s) <= 200 else s[:197] + "..."


def _reader_error(e: yaml.reader.ReaderError, text: str, file: str) -> MechanismError:
    """A character YAML does not allow (a control character, mostly), with its line and column."""
    pos = e.position if isinstance(e.position, int) and 0 <= e.position <= len(text) else None
    line = text.count("\n", 0, pos) + 1 if pos is not None else None
    col = f" in column {pos - text.rfind(chr(10), 0, pos)}" if pos is not None else ""
    ch = e.character if isinstance(e.character, int) else ord(e.character)
    return MechanismError(
        f"not valid YAML: non-printable character #x{ch:04x}{col}; remove it (of the control characters, "
        "YAML allows only tab and line breaks)", file=file, line=line)


def _check_expansion(root: yaml.Node, file: str) -> None:
    """Refuse a document whose aliases expand to more than `MAX_ALIAS_NODES` extra nodes.

    The expanded size of each node (1 + its children's, an alias counting as the whole
    node it names) is computed once per node, bottom-up, without recursion; a node
    reached again while being sized (a recursive alias) is left to the constructor, which
    refuses it.
    """
    size: dict[int, int] = {}
    active: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            active.discard(key)
            size[key] = 1 + sum(size.get(id(c), 0) for c in _children(node))
            continue
        if key in size or key in active:
            continue
        active.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in _children(node) if id(c) not in size)
    written = len(size)
    limit = written + MAX_ALIAS_NODES
    if size[id(root)] > limit:
        raise MechanismError(f"YAML aliases expand to more than {limit:,} nodes (a 'billion laughs' file?); "
                             "write the values out or use fewer aliases", file=file,
                             line=_line_of_excess(root, size, limit))


def _line_of_excess(node: yaml.Node, size: dict[int, int], limit: int) -> int:
    """The line of the innermost mapping key whose value expands beyond ``limit``."""
    line = node.start_mark.line + 1
    while isinstance(node, yaml.MappingNode):
        over = [(k, v) for k, v in node.value if size.get(id(v), 0) > limit]
        if not over:
            break
        line, node = over[0][0].start_mark.line + 1, over[0][1]
    return line


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return node.value
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return []


def key_line(file, keys: list[str]) -> int | None:
    """The line of the key path ``keys`` (``["config", "sampling", "per_dimension"]``) in the YAML file
    ``file``; None if the file cannot be read or lacks it (the file is read again: for a message)."""
    try:
        node = read_yaml(read_text_file(file), str(file))
    except (OSError, UnicodeDecodeError, MechanismError):
        return None
    line = None
    for k in keys:
        if not isinstance(node, dict) or k not in node:
            return None
        line = getattr(node, "key_lines", {}).get(k)
        node = node[k]
    return line
