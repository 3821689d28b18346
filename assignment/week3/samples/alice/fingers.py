"""Q5: Kim's counting rule for soft fingers (4 fingertip stiffnesses each), Kf diagonal."""
per_finger = 4
c_table = [[per_finger * k - n * (n + 1) // 2 for n in range(2, 7)] for k in range(2, 6)]
min_fingers = next(k for k in range(1, 50) if per_finger * k >= 6 * 7 // 2)
for k, row in zip(range(2, 6), c_table):
    print(k, "fingers:", row)
