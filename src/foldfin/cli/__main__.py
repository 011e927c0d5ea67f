"""``python -m foldfin.cli``: the ``foldfin`` command."""

from foldfin.cli import main

main()
