"""`python -m neurocb.cli`: the `neurocb` command."""

from . import main

main()
