"""``python -m study_app.cli``: the same as the ``ase-study`` command."""

import sys

from study_app.cli import main

sys.exit(main())
