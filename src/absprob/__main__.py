"""``python -m absprob``: the same as the ``absprob`` command."""

import sys

from .cli import main

sys.exit(main())
