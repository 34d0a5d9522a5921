"""``python -m pathinvariant`` runs the command-line interface."""

import sys

from pathinvariant.cli import main

sys.exit(main())
