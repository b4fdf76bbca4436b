"""Repository-wide pytest setup.

Doctests print numpy scalars; numpy >= 2 writes them as ``np.float64(0.5)``,
numpy 1.24 (Debian 12, under which the YADE tests run) as ``0.5``. Printing
them the 1.x way under both keeps one set of doctests valid for both.
"""

import numpy as np

if int(np.__version__.split(".")[0]) >= 2:
    np.set_printoptions(legacy="1.25")
