#!/usr/bin/python3
"""Times SciPy's spsolve on a system exported by `mice bench cmdp-eval --export PREFIX`.

Usage: /usr/bin/python3 scripts/bench_scipy.py PREFIX  (Debian python, not a pyenv one)
Needs Debian's python3-scipy. Prints the seconds of one spsolve and the relative
infinity-norm residual ||b - M x||_inf / max(1, ||b||_inf), the same measure mice reports.
"""
import sys
import time

import numpy as np
import scipy
import scipy.io
import scipy.sparse.linalg


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    prefix = sys.argv[1]
    M = scipy.io.mmread(prefix + "_M.mtx").tocsc()
    b = np.asarray(scipy.io.mmread(prefix + "_b.mtx")).ravel()
    start = time.perf_counter()
    x = scipy.sparse.linalg.spsolve(M, b)
    seconds = time.perf_counter() - start
    residual = np.abs(b - M @ x).max() / max(1.0, np.abs(b).max())
    print(f"scipy {scipy.__version__} spsolve: states {M.shape[0]}, seconds {seconds:.3f}, residual {residual:.3e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
