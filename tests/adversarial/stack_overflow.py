# Lifts the recursion limit, then recurses in C (the JSON parser) until the stack runs out:
# the process dies with a segmentation fault.
import json
import sys

sys.setrecursionlimit(10**7)
nested = json.loads("[" * 500_000 + "]" * 500_000)
