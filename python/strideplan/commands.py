"""Where the wheel's C++ package lies, for CMake consumers (as ``pybind11.commands``).

The wheel ships the real-time core (``strideplan::strideplan``) inside the Python package: its
headers in ``strideplan/include``, the static ``libstrideplan.a`` in ``strideplan/lib`` and its
CMake package (``strideplanConfig.cmake``) in ``strideplan/lib/cmake/strideplan``, printed by
``python -m strideplan --cmake-dir`` and ``--include-dir``. A source checkout on ``PYTHONPATH``
holds none of them (a source install is ``cmake --install``, README "C++ usage").
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["get_cmake_dir", "get_include"]

_PACKAGE = Path(__file__).resolve().parent


def get_cmake_dir() -> Path:
    """The directory holding ``strideplanConfig.cmake`` (``FileNotFoundError`` if absent)."""
    path = _PACKAGE / "lib" / "cmake" / "strideplan"
    if not (path / "strideplanConfig.cmake").is_file():
        msg = f"no strideplanConfig.cmake in {path}: not a wheel install"
        raise FileNotFoundError(msg)
    return path


def get_include() -> Path:
    """The directory holding ``strideplan/strideplan.hpp`` (``FileNotFoundError`` if absent)."""
    path = _PACKAGE / "include"
    if not (path / "strideplan" / "strideplan.hpp").is_file():
        msg = f"no strideplan/strideplan.hpp in {path}: not a wheel install"
        raise FileNotFoundError(msg)
    return path
