"""``python -m wheel_rail_adhesion``: the command line of :mod:`wheel_rail_adhesion.cli.main`,
run as the console script runs it."""

import sys

from wheel_rail_adhesion.cli.main import console_script

sys.exit(console_script())
