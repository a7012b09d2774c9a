"""``python3 -m yade_ext.sweep TABLE SCRIPT ...``: the command line, as bin/yade-sweep runs it."""
import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
