"""``python -m gyroctl`` runs the command line."""

import sys

from gyroctl.cli import main

sys.exit(main())
