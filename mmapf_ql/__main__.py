from mmapf_ql.cli import main

raise SystemExit(main())
