import sys

from clshade.cli import main

sys.exit(main())
