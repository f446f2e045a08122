"""``python -m hydrofem.cli`` runs the command line (as the ``hydrofem`` script does)."""

from . import run

run()
