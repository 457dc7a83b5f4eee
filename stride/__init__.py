"""stride: safety-guaranteed robot task planning.

A mission file is compiled into GR(1) games, solved symbolically, certified independently, and
emitted as standalone C and Python controller tables; the runtime executes them.
"""

__version__ = "0.1.0"
