from pyliggghts.tools.cli import main

raise SystemExit(main())
