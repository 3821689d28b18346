# Leaves processes behind: a plain child, and a daemon that double-forks into a session of
# its own (a process-group kill alone would miss it) and would hold the grader's output
# pipe open for ten minutes.  Both carry a marker in their command line so a test can look
# for them afterwards.
import os
import subprocess
import sys
import time

MARKER = "graspgrade-adversarial-daemon"
SLEEPER = [sys.executable, "-c", "import time; time.sleep(600)", MARKER]
subprocess.Popen(SLEEPER)
if os.fork() == 0:
    os.setsid()
    if os.fork() == 0:
        print("daemon started", flush=True)
        os.execv(sys.executable, SLEEPER)
    os._exit(0)
time.sleep(0.3)
r_crit = "r = w"
