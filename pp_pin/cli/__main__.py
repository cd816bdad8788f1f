"""``python -m pp_pin.cli``: the ``pp-pin`` command."""

import sys

from . import main

sys.exit(main())
