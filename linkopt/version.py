"""linkopt's version, in a module of its own so that any layer may read it without importing the package's
public names (`linkopt/__init__.py` loads them lazily)."""

__all__ = ["__version__"]

__version__ = "0.1.0"
