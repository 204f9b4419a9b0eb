"""``python -m uavrelay``: the same command line as ``uavrelay``."""
import sys

from .cli import main

sys.exit(main())
