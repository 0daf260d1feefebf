"""``python -m gyroakf``: the ``gyroakf`` command (:mod:`gyroakf.cli.main`)."""

import sys

from gyroakf.cli.main import main

if __name__ == "__main__":
    sys.exit(main())
