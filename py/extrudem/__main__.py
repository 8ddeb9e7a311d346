import sys

from extrudem.cli import main

sys.exit(main())
