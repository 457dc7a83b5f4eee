"""stride.compiler — Game IR, encoding, BDD back ends, GR(1) solver, strategies, certify, emit."""
