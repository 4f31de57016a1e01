"""The one lazy seam engine (`linkopt.lazy.lazy_seam`) that every layer's ``__init__`` uses."""

from __future__ import annotations

import subprocess
import sys
import types

import pytest

from linkopt.lazy import lazy_seam


def _package(name: str, table: dict, before=None):
    pkg = types.ModuleType(name)
    pkg.__path__ = []
    sys.modules[name] = pkg
    pkg.__getattr__, pkg.__dir__ = lazy_seam(name, table, before)
    return pkg


def test_a_name_is_imported_from_its_module_on_first_use_and_bound(monkeypatch):
    seen = []
    pkg = _package("linkopt_seam_probe", {"sqrt": "math_probe"}, before=seen.append)
    probe = types.ModuleType("linkopt_seam_probe.math_probe")
    probe.sqrt = lambda x: x ** 0.5
    monkeypatch.setitem(sys.modules, "linkopt_seam_probe.math_probe", probe)
    try:
        assert "sqrt" in dir(pkg) and "sqrt" not in vars(pkg)
        assert pkg.sqrt(9.0) == 3.0
        assert vars(pkg)["sqrt"] is probe.sqrt  # bound: the hook is not asked again
        assert seen == ["math_probe"]
        with pytest.raises(AttributeError, match="'linkopt_seam_probe' has no attribute 'cbrt'"):
            pkg.cbrt
    finally:
        del sys.modules["linkopt_seam_probe"]


def test_the_io_seam_registers_the_export_formats_before_the_registry_is_used():
    code = ("import sys, linkopt.io as io; assert 'linkopt.io.mjcf' not in sys.modules; fmts = io.EXPORT_FORMATS; assert {'mjcf', 'urdf'} <= set(fmts), fmts; "
            "assert {'linkopt.io.mjcf', 'linkopt.io.urdf'} <= set(sys.modules)")
    subprocess.run([sys.executable, "-c", code], check=True)
