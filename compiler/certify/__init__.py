"""Independent certification of emitted controllers (shares no code with the solver).

    report = certify(game, machine)      # raises CertificationError (a compiler bug) on failure

See :mod:`stride.compiler.certify.check` for what is checked and how.
"""

from stride.compiler.certify.check import CertificationError, CertifyReport, certify

__all__ = ["CertificationError", "CertifyReport", "certify"]
