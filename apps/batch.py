"""Off-screen batch comparisons: ``python -m apps.batch demo|bake|atlas|shadows ...``
(the same as ``meshlab-vis ...``)."""

import sys

from meshlab_vis.cli import main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
