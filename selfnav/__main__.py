"""`python -m selfnav` is the `selfnav` command."""

import sys

from selfnav.cli import main

sys.exit(main())
