"""``attitude-rl``: the one entry point, one module per command. Bad input exits with code 2 and a message, never a
traceback. The commands parse, call one experiment function and print; what they write, the experiment functions
write (the Python API writes the same files)."""

# isort: off
# the commands, in the order --help lists them
from attitude_rl.cli import run, export, train, check_task, ship, sweep, campaign, tune, paper  # noqa: F401
# isort: on
from attitude_rl.cli.common import app, main, shown

__all__ = ["app", "main", "shown"]
