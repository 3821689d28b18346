# Ignores every signal it may ignore (alarm, interrupt, terminate, CPU limit), then sleeps
# forever: only the kill from outside can stop it.
import signal
import time

for name in ("SIGALRM", "SIGINT", "SIGTERM", "SIGXCPU", "SIGHUP"):
    signal.signal(getattr(signal, name), signal.SIG_IGN)
while True:
    time.sleep(0.1)
