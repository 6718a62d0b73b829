"""Desktop viewer entry point: ``python -m apps.viewer [PATH] [--screenshot OUT.png] ...``
(the same as ``meshlab-vis view``)."""

import sys

from meshlab_vis.cli import main

if __name__ == "__main__":
    sys.exit(main(["view", *sys.argv[1:]]))
