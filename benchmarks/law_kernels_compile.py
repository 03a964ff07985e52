"""Time the first calls of every friction-law kernel (softslip._law_kernels): numba's compile.

Run it with an empty numba cache to measure the compile, then again to measure loading the
cache (docs/performance.md, "Friction laws"):

    d=$(mktemp -d); NUMBA_CACHE_DIR=$d /usr/bin/time python benchmarks/law_kernels_compile.py
    NUMBA_CACHE_DIR=$d /usr/bin/time python benchmarks/law_kernels_compile.py

It calls, once each, the patch law's Table-1 rows (slippage, incipient), load ratio and
maximum-dissipation wrench for both shapes (rectangle and disc) and the LuGre law's row, rate
and relaxation rate. Nothing is written.
"""

from __future__ import annotations

import time

import numpy as np

t0 = time.perf_counter()
from softslip.contact.base import ContactState  # noqa: E402
from softslip.contact.lugre import LuGreLaw  # noqa: E402
from softslip.contact.patch import PatchLaw  # noqa: E402

t1 = time.perf_counter()
out = np.empty(5)
s = np.array([0.01, 0.02, 1.0])
for law, lam in ((PatchLaw.rectangle(0.2, 0.15), 0.07), (PatchLaw.disc(3.0), 0.003)):
    law.table1_numbers(out, ContactState.SLIPPAGE, s, s, 0.3, lam)
    law.table1_numbers(out, ContactState.INCIPIENT, s, s, 0.3, lam)
    law.load_ratio(np.array([0.1, 0.1, 0.001]), 1.0, 0.3, lam)
    law.max_dissipation_wrench(np.array([0.1, 0.2, 3.0]), np.eye(3), 0.3, 1.0, lam)
lugre = LuGreLaw()
lugre.table1_numbers(out, ContactState.SLIPPAGE, None, s, 0.3, 0.01, np.zeros(3))
lugre.rate(np.zeros(3), s, 0.3, 0.01)
lugre.decay_rate(np.zeros(3), s, 0.3, 0.01)
t2 = time.perf_counter()
print(f"imports {t1 - t0:.2f} s, first calls of every law kernel {t2 - t1:.2f} s")
