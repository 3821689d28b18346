# Writes one 100 MB file where it runs: the file-size limit stops it at 64 MB.
import sympy

r_crit = sympy.Symbol("w")
with open("big.bin", "wb") as out:
    for _ in range(100):
        out.write(bytes(1 << 20))
