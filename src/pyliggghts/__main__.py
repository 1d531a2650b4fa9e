from pyliggghts.cli import main

raise SystemExit(main())
