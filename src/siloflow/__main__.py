"""python -m siloflow: the siloflow command line (siloflow.cli)."""
import sys

from .cli import main

sys.exit(main())
