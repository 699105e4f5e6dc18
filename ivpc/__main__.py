from ivpc.cli import main

raise SystemExit(main())
