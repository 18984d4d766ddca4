"""``python -m motionid``: the ``motionid`` command."""

import sys

from motionid.cli import main

sys.exit(main())
