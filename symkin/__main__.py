from symkin._startup import main

raise SystemExit(main())
