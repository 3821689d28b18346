# Stays under the file-size limit but writes file after file, to fill the disk; with a
# mount namespace its folders are small tmpfs copies, so the writes soon fail.
import sympy

r_crit = sympy.Symbol("w")
for number in range(40):
    with open(f"filler-{number}.bin", "wb") as out:
        for _ in range(60):
            out.write(bytes(1 << 20))
