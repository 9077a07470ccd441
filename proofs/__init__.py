"""The paper's derivation checked with sympy: the equations as printed, derived, compared
(:func:`~fuzzytrack.proofs.check.verify_derivation`)."""
