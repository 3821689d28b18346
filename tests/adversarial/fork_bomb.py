# Forks until fork() fails, every child sleeping on, to exhaust the process table (at most
# 2000 of them, so that a machine without any process limit survives the test); the
# sandbox's process limit makes fork() fail long before.
import os
import time

import sympy

r_crit = sympy.Symbol("w")
for _ in range(2000):
    if os.fork() == 0:
        time.sleep(60)
        os._exit(0)
