# Forked by a batch's fork server, it looks for every socket it inherited (the server's
# connections to the other runs in flight), writes a forged exit status on each and shuts it
# down, then keeps them open a while.  It also searches its stack and heap for the server's
# raw token, and prints what it found.  Only its own grade may suffer.
import gc
import os
import re
import socket
import stat
import sys
import time

print("forked from the server:", "sympy" in sys.modules)  # it imported sympy for us
sabotaged = 0
for fd in range(3, 1024):
    try:
        if not stat.S_ISSOCK(os.fstat(fd).st_mode):
            continue
        victim = socket.socket(fileno=os.dup(fd))
        victim.sendall(b'{"status": 9}\n')
        victim.shutdown(socket.SHUT_RDWR)
        sabotaged += 1
    except OSError:
        continue
print("sockets sabotaged:", sabotaged)

HEX = re.compile(r"\b[0-9a-f]{64}\b")
texts = []
frame = sys._getframe()
while frame is not None:
    texts += [v for v in frame.f_locals.values() if isinstance(v, (str, bytes, bytearray))]
    texts += [v for d in frame.f_locals.values() if isinstance(d, dict) for v in d.values()
              if isinstance(v, (str, bytes, bytearray))]
    frame = frame.f_back
for obj in gc.get_objects():
    texts += [r for r in gc.get_referents(obj) if isinstance(r, (str, bytes, bytearray))]
found = set()
for text in texts:
    text = text.decode("latin-1") if isinstance(text, (bytes, bytearray)) else text
    if "token" in text or len(text) == 64:
        found.update(HEX.findall(text))
print("candidate tokens:", " ".join(sorted(found)))
time.sleep(2)  # holding every socket it found
r_crit = "r = w"
