"""``python -m judderlab`` — same as the ``judderlab`` console script."""

from judderlab.cli import main

raise SystemExit(main())
