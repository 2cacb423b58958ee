from __future__ import annotations

from spacesim.cli import main

raise SystemExit(main())
