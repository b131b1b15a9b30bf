"""Entry point of `python -m genome`."""

import sys

from genome.cli import main

sys.exit(main())
