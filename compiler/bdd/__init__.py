"""BDD back ends behind one narrow protocol (oxidd default, dd.cudd with reordering)."""
