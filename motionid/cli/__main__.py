"""``python -m motionid.cli``: the ``motionid`` command."""

import sys

from motionid.cli import main

sys.exit(main())
