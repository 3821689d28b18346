# %% [markdown]
# ## Q5 How many soft fingers does a task need?
# With independent compliance modulation (Kf diagonal) each soft finger contributes four
# fingertip stiffnesses, and an n x n operational stiffness Ko has n(n+1)/2 independent
# entries. Fill `c_table` with (c) = (a) − (b) for 2 to 5 fingers (rows) and Ko from 2x2 to
# 6x6 (columns), and `min_fingers` with the fewest soft fingers that can set a full 6x6 Ko.

# %%
# BEGIN SOLUTION
per_finger = 4
c_table = [[per_finger * k - n * (n + 1) // 2 for n in range(2, 7)] for k in range(2, 6)]
min_fingers = next(k for k in range(1, 50) if per_finger * k >= 6 * 7 // 2)
# END SOLUTION
# BEGIN STARTER
c_table = None  # a 4 x 5 table: rows 2..5 fingers, columns Ko 2x2 .. 6x6
min_fingers = None
# END STARTER
c_table, min_fingers
