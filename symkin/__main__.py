from symkin.cli import main

raise SystemExit(main())
