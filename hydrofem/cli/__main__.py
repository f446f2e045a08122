"""``python -m hydrofem.cli`` runs the command line (as the ``hydrofem`` script does)."""

import sys

from . import main

sys.exit(main())
