"""``python -m touchpath.cli``: the ``touchpath`` console command (touchpath.cli.main)."""

from touchpath.cli.main import main

raise SystemExit(main())
