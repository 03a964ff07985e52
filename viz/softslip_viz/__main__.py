"""``python -m softslip_viz DIR ...``: the same as ``softslip replay DIR ...``."""

import sys

from .cli import main

sys.exit(main())
