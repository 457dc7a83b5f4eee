"""BDD back ends behind one narrow protocol (oxidd default, dd.cudd with reordering).

:func:`make_manager` is the one entry point; the solver sees only
:class:`~stride.compiler.bdd.protocol.Manager`.
"""

from __future__ import annotations

from stride.compiler.bdd.protocol import Function, Manager, Renaming, VarSet

BACKENDS: tuple[str, ...] = ("oxidd", "cudd")
"""Back-end names accepted by :func:`make_manager`, the default first."""

__all__ = ["BACKENDS", "Function", "Manager", "Renaming", "VarSet", "make_manager"]


def make_manager(backend: str = "oxidd", *, reordering: bool | None = None) -> Manager:
    """A fresh, empty manager of the named back end.

    ``reordering=None`` takes the back end's default: off for oxidd (which has no dynamic
    reordering, so ``True`` is refused), group sifting on for cudd.  Raises
    :class:`ValueError` naming the known back ends for an unknown name.
    """
    if backend == "oxidd":
        from stride.compiler.bdd.oxidd_backend import OxiddManager

        ox = OxiddManager()
        if reordering:
            ox.set_reordering(True)  # raises: explains that oxidd cannot reorder
        return ox
    if backend == "cudd":
        from stride.compiler.bdd.cudd_backend import CuddManager

        return CuddManager(reordering=True if reordering is None else reordering)
    known = ", ".join(repr(b) for b in BACKENDS)
    raise ValueError(f"unknown BDD back end {backend!r}; the back ends are {known}")
