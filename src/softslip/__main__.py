"""``python -m softslip`` is the ``softslip`` command."""

from .cli import main

if __name__ == "__main__":
    raise SystemExit(main())
