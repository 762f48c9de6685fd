"""``python -m rotcyl.cli``: the command line."""

import sys

from rotcyl.cli.main import main

sys.exit(main())
