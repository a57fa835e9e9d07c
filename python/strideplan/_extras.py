"""Optional dependencies: one check that the modules of an extra are installed.

numpy is the only run-time dependency. The extras of the package (``pip install ".[EXTRA]"``)
add the figures (``plot``: matplotlib), the MuJoCo check (``validate``: mujoco), the stance-force
MPC study (``mpc``: osqp, scipy), SciPy's integrators and optimisers of the protraction and
hopper studies (``studies``: scipy, threadpoolctl) and the Dask sweeps (``sweep``). Code that
needs one calls :func:`require_extra` before its work starts; it raises
:class:`~strideplan.errors.MissingExtraError` naming the extra to install.
"""

from __future__ import annotations

import importlib.util

from .errors import MissingExtraError

__all__ = ["has_module", "require_extra"]


def has_module(name: str) -> bool:
    """Whether the top-level module ``name`` can be imported, found without importing it (a
    module set to None in ``sys.modules``, as tests block one, counts as missing)."""
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):  # a broken or half-imported package
        return False


def require_extra(extra: str, *modules: str, needed_by: str) -> None:
    """Raise :class:`~strideplan.errors.MissingExtraError` unless every top-level module of
    ``modules`` is installed.

    Args:
        extra: the package's extra that installs them (``plot``, ``validate``, ``mpc``,
            ``studies``, ``sweep``).
        modules: top-level module names (``"scipy"``, not ``"scipy.integrate"``).
        needed_by: what needs them, the start of the message (``"--plot"``, ``"the MuJoCo
            check"``).
    """
    missing = tuple(m for m in modules if not has_module(m))
    if missing:
        raise MissingExtraError(
            f"{needed_by} needs {', '.join(missing)} (not installed): install the {extra} "
            f'extra: pip install ".[{extra}]"',
            extra,
            missing,
        )
