import sys

from tampddl.cli import main

sys.exit(main())
