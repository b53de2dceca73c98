"""Two scenes in two threads against one alone (the solve runs without the GIL):
prints the wall-time ratio, the best of REPS.  OPENBLAS_NUM_THREADS=1 python3 bench_threads.py"""
import concurrent.futures
import os
import sys
import time

import lcebeam

T_END = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
REPS = 3


def one():
    return lcebeam.load("oscill").set(t_end=T_END).run()


def wall(f):
    t, c = time.perf_counter(), time.process_time()
    f()
    w = time.perf_counter() - t
    used.append((time.process_time() - c) / w)
    return w


used = []


def two():
    with concurrent.futures.ThreadPoolExecutor(2) as ex:
        list(ex.map(lambda _: one(), range(2)))


t1 = min(wall(one) for _ in range(REPS))
c1 = max(used)
used.clear()
t2 = min(wall(two) for _ in range(REPS))
c2 = max(used)
# cores used = process CPU time / wall time: above 1 only if the two solves ran at once
print("oscill t_end = %g s: one %.3f s (%.2f cores used), two in two threads %.3f s (%.2f cores used): "
      "ratio %.2f (cores: %d, load average %s)" % (T_END, t1, c1, t2, c2, t2 / t1, os.cpu_count(),
                                                 " ".join("%.1f" % x for x in os.getloadavg())))
