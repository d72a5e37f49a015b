"""``python -m uavplan``: the ``uavplan`` command (``uavplan.pipeline.cli``), for a Python whose
scripts folder is not on the PATH."""

import sys

from uavplan.pipeline.cli import main

sys.exit(main())
