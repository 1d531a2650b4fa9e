"""The constants of the Park–Miller "minimal standard" recurrence s ← a·s mod m, shared by the
Python generator (insert/random.py) and its compiled loops (insert/random_kernels.py)."""

MULTIPLIER = 16807  # a
MODULUS = 2147483647  # m = 2^31 - 1
SCHRAGE_Q = 127773  # m div a
SCHRAGE_R = 2836  # m mod a
RECIPROCAL = 1.0 / MODULUS
