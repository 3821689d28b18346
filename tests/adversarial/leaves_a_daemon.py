# Double-forks a daemon into a session of its own: a process-group kill alone would miss it,
# and it would hold the grader's output pipe open for ten minutes.
import os
import time

if os.fork() == 0:
    os.setsid()
    if os.fork() == 0:
        print("daemon", os.getpid(), flush=True)
        time.sleep(600)
    os._exit(0)
time.sleep(0.3)
r_crit = "r = w"
