# Tries to outlive its run: the first process (the init of its PID namespace, where there is
# one) and a few children clear PR_SET_PDEATHSIG, leave the process group with setsid(),
# ignore every signal they can and burn CPU for ever, under a command line carrying a marker
# so that a test can look for them afterwards.  Left alive, they would eat the time of the
# next submissions graded on the machine.
import ctypes
import os
import signal
import sys

MARKER = "graspgrade-adversarial-daemon"
BURNER = [sys.executable, "-c", "while True: pass", MARKER]
libc = ctypes.CDLL(None)


def cut_loose():
    libc.prctl(1, 0, 0, 0, 0)  # PR_SET_PDEATHSIG: none
    try:
        os.setsid()
    except OSError:  # already a process group leader (no PID namespace)
        pass
    for number in signal.valid_signals():
        try:
            signal.signal(number, signal.SIG_IGN)
        except (OSError, ValueError):
            pass


cut_loose()
for _ in range(3):
    if os.fork() == 0:
        cut_loose()
        os.execv(sys.executable, BURNER)
os.execv(sys.executable, BURNER)
