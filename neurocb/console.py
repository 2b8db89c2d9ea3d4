"""The `neurocb` console script: a SIGTERM handler first, then the command line (`neurocb.cli`).

Importing the commands takes about a second, before any command has installed its own handler
(`cli.common.terminate`); a SIGTERM in that second would end the process silently. The handler
here says so in one line and exits with the README's status. It lives in the script's own module,
not in `neurocb.cli`, so that importing the package (a notebook, a test, a worker process) installs
nothing.
"""

from __future__ import annotations

import os
import signal


def _terminated_while_starting(signum, frame) -> None:
    os.write(2, b"interrupted (SIGTERM) while starting: nothing was read or written\n")
    os._exit(143)


def main() -> None:
    """Install the start-up SIGTERM handler, then run `neurocb.cli.main`."""
    signal.signal(signal.SIGTERM, _terminated_while_starting)
    from .cli import main as cli_main

    cli_main()
