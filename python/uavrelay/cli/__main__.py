"""``python -m uavrelay.cli``: the same program as ``uavrelay``."""
import sys

from . import main

sys.exit(main())
