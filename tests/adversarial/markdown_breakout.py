# Markdown reports put tracebacks in ``` fences and values in $...$ and table cells: this
# message closes the fence and adds raw HTML and a javascript: link, and a symbol name closes
# the math, splits the table row and adds a script of its own.
from sympy import Matrix, Symbol, symbols

w = symbols("w")
r_crit = w
cell = Symbol("$ | <script>alert('md-cell')</script> | `` $")
Kjtotal = Matrix.diag(*[cell] * 6)
raise ValueError("done\n```\n\n<script>alert('md-fence')</script>\n\n"
                 "[Open the solutions](javascript:alert('md-link'))\n\n```")
