"""``python -m moveplan``: the same program as the ``moveplan`` console script."""

from moveplan.cli import entry

entry()
