"""``python -m attitude_rl.cli``: the ``attitude-rl`` command."""

from attitude_rl.cli import main

main()
