"""``python -m wheel_rail_adhesion``: the command line of :mod:`wheel_rail_adhesion.cli.main`."""

import sys

from wheel_rail_adhesion.cli.main import main

sys.exit(main())
