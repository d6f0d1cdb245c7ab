"""The symbolic derivation of icsus (sympy, symbols only): see derivation/README.md."""

import os

# sympy memoizes its constructors and many pure functions in an LRU cache of SYMPY_CACHE_SIZE
# entries (1000 by default, read when sympy is first imported). The derivation's trees outgrow
# that: with 50000 entries a derivation takes about a fifth less CPU (measured 17-23 s against
# 24-26 s, serially, on the 2-core machine). The cache holds results equal to recomputing them,
# so the bytes written do not change; a value set in the environment is kept.
os.environ.setdefault("SYMPY_CACHE_SIZE", "50000")
