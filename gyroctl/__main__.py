"""``python -m gyroctl`` runs the command line."""

import sys

from gyroctl.app.cli import main

sys.exit(main())
