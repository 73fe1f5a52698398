"""``python -m moveplan``: the same program as the ``moveplan`` console script."""

import sys

from moveplan.cli import main

sys.exit(main())
