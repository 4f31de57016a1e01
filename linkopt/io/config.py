"""The run configuration read from files: defaults, checking with file:line, precedence (format spec,
"Run configuration").

Precedence, low to high: the defaults of `linkopt.runconfig.RunConfig` (mirrored by
``configs/default.yaml``), a configuration file, the mechanism file's ``config:`` block, command-line
flags. `load_config` reads and checks a file against the defaults' shape (every key known, every
value of the default's type) and each numeric key against its range (`linkopt.runconfig.CONFIG_RANGES`),
each error naming the file, the key's path and its line; ``barrier.m`` must be below ``barrier.M``
where one mapping gives either; a ``terms:`` block is checked by the terms it names
(`linkopt.analysis.check_term_settings`). `resolve_config` builds the `RunConfig` the library reads.
"""

from __future__ import annotations

import os
from typing import Any, Mapping

from ..analysis import TERMS, check_term_settings
from ..errors import MechanismError, ParameterError
from ..model import Mechanism
from ..runconfig import CONFIG_RANGES, RunConfig, barrier_ordered, in_range, merge_mappings, range_text
from .checks import Context, expect_keys, expect_mapping, expect_number, expect_vector
from .examples import examples_dir, shipped_config
from .messages import describe
from .yaml_source import key_line, read_text_file, read_yaml

__all__ = ["DEFAULT_CONFIG", "CONFIG_RANGES", "merge_config", "check_config", "load_config", "resolve_config",
           "config_origin", "config_error"]

#: the defaults (`RunConfig`'s)
DEFAULT_CONFIG = RunConfig()
_TEMPLATE: dict[str, Any] = {k: v for k, v in DEFAULT_CONFIG.as_dict().items() if k != "terms"}
#: the merge of partial configuration mappings (`linkopt.runconfig.merge_mappings`)
merge_config = merge_mappings


def check_config(ctx: Context, d, template=None, _key: str = "") -> dict:
    """A configuration mapping checked against ``template`` (default: the whole configuration's shape),
    with file:line errors; returns the checked (partial) mapping."""
    template = _TEMPLATE if template is None else template
    d = expect_mapping(ctx, d, "a configuration mapping")
    expect_keys(ctx, d, list(template) + (["terms"] if not _key else []))
    out = {}
    for k, v in d.items():
        c = ctx.child(d, k)
        if k == "terms" and not _key:
            out[k] = _check_terms(c, v)
            continue
        t, key = template[k], f"{_key}{k}"
        if isinstance(t, dict):
            out[k] = check_config(c, v, t, key + ".")
        elif isinstance(t, list):
            out[k] = list(expect_vector(c, v, len(t), f"a list of {len(t)} numbers"))
            for i, x in enumerate(out[k]):
                _check_range(c.child(v, i), key, x, "a number", v[i])
        elif isinstance(t, bool):
            if not isinstance(v, bool):
                raise c.error(f"expected true or false, got {describe(v)}")
            out[k] = v
        elif isinstance(t, int):
            if isinstance(v, bool) or not isinstance(v, int):
                raise c.error(f"expected {range_text(key, 'a whole number')}, got {describe(v)}")
            out[k] = _check_range(c, key, v, "a whole number")
        else:
            out[k] = _check_range(c, key, expect_number(c, v), "a number", v)
    if _key == "sampling.barrier.":
        _check_barrier(ctx, d, out, template)
    return out


def _check_range(c: Context, key: str, x, what: str, given=None):
    """``x`` if it lies in the range of ``key`` (`CONFIG_RANGES`), else one error naming the range."""
    if key in CONFIG_RANGES:
        if not in_range(key, x):
            raise c.error(f"expected {range_text(key, what)}, got {describe(x if given is None else given)}")
    elif what == "a whole number" and x < 0:
        raise c.error(f"expected a whole number ≥ 0, got {describe(x)}")
    return x


def _check_barrier(ctx: Context, d: dict, out: dict, template: dict) -> None:
    """The barrier falls from M at a range's end to m at ε inside: m < M."""
    m, M = out.get("m", template["m"]), out.get("M", template["M"])
    if "m" in out or "M" in out:
        if not barrier_ordered(m, M):
            raise ctx.child(d, "m" if "m" in out else "M").error(
                f"expected m < M (the barrier falls from M at a range's end to m inside it), got m = {m:g}, M = {M:g}")


def _check_terms(ctx: Context, d) -> dict:
    """``terms: {NAME: {...}}``: each block checked by the registered term it names."""
    d = expect_mapping(ctx, d, "a mapping of objective terms to their settings")
    expect_keys(ctx, d, [name for name, term in TERMS.items() if term.settings])
    out = {}
    for name, block in d.items():
        c = ctx.child(d, name)
        block = expect_mapping(c, block, f"the settings of the term {name}")
        try:
            out[name] = check_term_settings(name, block)
        except ParameterError as e:
            raise c.child(block, e.parameter).error(e.message) if e.parameter in block else c.error(e.message)
    return out


def _checked_file(path: str | os.PathLike | None) -> dict:
    """A configuration file's mapping, checked (empty for None)."""
    if path is None:
        return {}
    path = shipped_config(path) or path
    file = str(path)
    try:
        text = read_text_file(path, "the configuration")
    except OSError as e:
        raise MechanismError(f"cannot read the configuration: {e.strerror or e}{_not_shipped(path)}",
                             file=file) from None
    except UnicodeDecodeError as e:
        raise MechanismError(f"cannot read the configuration: not UTF-8 text ({e.reason})", file=file) from None
    doc = read_yaml(text, file)
    if doc is None:
        doc = {}
    return check_config(Context(file, "", 1), doc)


def load_config(path: str | os.PathLike | None) -> RunConfig:
    """A run configuration file over the defaults (None: the defaults).

    A bare name (``five_bar_quick`` or ``five_bar_quick.yaml``) that is not an existing file is the
    shipped configuration of that name (`linkopt.io.shipped_config`)."""
    return RunConfig.from_mapping(_checked_file(path))


def _not_shipped(path) -> str:
    """For a bare name that is no file: that it is no shipped configuration either, and which are."""
    text = os.fspath(path)
    if "/" in text or os.sep in text or os.path.exists(text) or len(os.fsencode(text)) > 255:
        return ""
    names = ", ".join(p.stem for p in sorted(examples_dir("configs").glob("*.yaml")))
    return f"; nor is {text!r} a shipped configuration (shipped: {names}; linkopt examples lists them)"


def resolve_config(mech: Mechanism, config_path=None, overrides: Mapping[str, Any] | None = None) -> RunConfig:
    """Defaults ← config file ← the mechanism's ``config:`` ← ``overrides`` (a partial mapping, e.g. a
    command line's flags), as the `RunConfig` the library reads."""
    cfg = merge_config(_checked_file(config_path), mech.config)
    bar = merge_config(_TEMPLATE["sampling"]["barrier"], cfg.get("sampling", {}).get("barrier"))
    if not barrier_ordered(bar["m"], bar["M"]):  # each file was checked alone; together they may still disagree
        raise MechanismError(
            f"expected m < M (the barrier falls from M at a range's end to m inside it), got m = {bar['m']:g}, "
            f"M = {bar['M']:g} from the configuration file and the mechanism's config block together",
            file=mech.source if config_path is None else str(config_path), path="sampling.barrier")
    return RunConfig.from_mapping(merge_config(cfg, overrides))


def _sets(d, keys: list[str]) -> bool:
    for k in keys:
        if not isinstance(d, Mapping) or k not in d:
            return False
        d = d[k]
    return True


def config_origin(mech: Mechanism, config_path, key: str) -> tuple[str, int | None] | None:
    """Where the resolved configuration's ``key`` (``"robustness.trials"``) was set: (file, line) of the
    mechanism file's ``config:`` block, else of the configuration file (a shipped name resolved), else
    None (the default). The file is read again for the line: only on the way to an error."""
    keys = key.split(".")
    if _sets(mech.config, keys):
        return mech.source, key_line(mech.source, ["config", *keys])
    if config_path is not None:
        path = shipped_config(config_path) or config_path
        line = key_line(path, keys)
        if line is not None:
            return str(config_path), line
    return None


def config_error(mech: Mechanism, config_path, key: str, message: str) -> MechanismError:
    """A `MechanismError` about the configuration value ``key``, at the file and line that set it (the
    mechanism file, without a line, for a default)."""
    where = config_origin(mech, config_path, key)
    file, line = where if where is not None else (mech.source, None)
    return MechanismError(message, file=file, path=key if where is None or not where[0] == mech.source
                          else f"config.{key}", line=line)
