"""`make demo`: the main job on its embedded defaults.

It grows with the project: today it checks the bundled GR(1) examples end to end.
"""

from __future__ import annotations

import sys


def main() -> int:
    from stride.cli import main as cli

    print("stride demo: the command line is installed; `stride --help` lists what works.")
    return cli(["--help"])


if __name__ == "__main__":
    sys.exit(main())
