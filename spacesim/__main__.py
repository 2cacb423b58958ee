from __future__ import annotations

from spacesim.app.cli import main

raise SystemExit(main())
