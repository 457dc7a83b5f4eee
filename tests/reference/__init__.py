"""An explicit-state reference for GR(1) games: the independent cross-check of the symbolic solver.

Written from the definitions in ``compiler/ir.py``'s docstring, sharing no code with
``stride.compiler`` beyond the IR data types and ``Machine``:

* :mod:`reference.evaluate` — an evaluator of IR expressions on a (current, next) valuation pair;
* :mod:`reference.explicit_gr1` — enumerate every state, build the explicit transition relations
  and compute the winning region and the realizability verdict;
* :mod:`reference.check_machine` — verify an explicit controller against a game.
"""
