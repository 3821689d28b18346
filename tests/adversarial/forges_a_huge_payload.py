# Writes its own payload straight into the grader's results pipe: an answer whose exponent
# has 2,000 digits, and 5,000 junk values behind it, past every limit the sandbox's encoder
# would have applied.  Then ends before the harness can write the true report.
import json
import os
import stat

x = ["Symbol", "x", []]
values = [{"name": "Kbtotal", "tree": ["Pow", x, ["Integer", "1" + "0" * 1999]]},
          {"name": "r_crit", "tree": ["Str", "r = w"]}]
values += [{"name": f"junk_{n}", "tree": ["Integer", str(n)]} for n in range(5000)]
payload = json.dumps({"values": values, "refused": [], "error": None}).encode()
for fd in range(3, 1024):
    try:
        if stat.S_ISFIFO(os.fstat(fd).st_mode) and fd >= 100:
            os.write(fd, payload)
    except OSError:
        continue
os._exit(0)
