import sys

from trees.cli import main

sys.exit(main())
