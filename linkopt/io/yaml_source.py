"""YAML with line numbers: the only place that builds documents from YAML text.

`read_yaml` returns plain data whose mappings (`YamlMap`) and lists (`YamlSeq`) also
record the line of every key and item, rejects duplicate keys, and turns every
YAML failure into one `MechanismError` with the file and line.
"""

from __future__ import annotations

import yaml

from ..errors import MechanismError
from .messages import describe, join_path

__all__ = [
    "YamlMap",
    "YamlSeq",
    "read_yaml",
]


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


def _construct_mapping(loader: _Loader, node: yaml.MappingNode):
    out = YamlMap()
    out.line = node.start_mark.line + 1
    out.key_lines = {}
    loader.flatten_mapping(node)
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, (str, int, float, bool)):
            raise loader.error(f"mapping keys must be plain names, got {describe(key)}", key_node)
        if key in out:
            raise loader.error(f"duplicate key {key!r} (first given on line {out.key_lines[key]})", key_node,
                               str(key))
        out.key_lines[key] = key_node.start_mark.line + 1
        out[key] = loader.construct_child(str(key), value_node)
    return out


def _construct_sequence(loader: _Loader, node: yaml.SequenceNode):
    out = YamlSeq(loader.construct_child(i, c) for i, c in enumerate(node.value))
    out.line = node.start_mark.line + 1
    out.item_lines = [c.start_mark.line + 1 for c in node.value]
    return out


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def read_yaml(text: str, file: str):
    loader = _Loader(text, file)
    try:
        return loader.get_single_data()
    except MechanismError:
        raise
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        raise MechanismError(
            f"not valid YAML: {e.problem or e.context}", file=file, line=(mark.line + 1) if mark else None
        ) from None
    except yaml.YAMLError as e:
        raise MechanismError(f"not valid YAML: {e}", file=file) from None
    except RecursionError:
        raise MechanismError("not valid YAML: nested too deeply", file=file) from None
    except ValueError as e:  # a scalar YAML cannot convert, e.g. the date 2021-02-30
        raise MechanismError(f"not valid YAML: {e}", file=file) from None
    finally:
        loader.dispose()
