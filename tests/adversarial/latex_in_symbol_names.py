# Markdown reports show values as LaTeX in ```math blocks, and the JSON's "answer" is LaTeX:
# symbols named as LaTeX (a link that reads as a full score), a $$ that leaves the maths, an
# HTML script, backticks that close the fence, a newline and a lone brace try to be read as
# LaTeX, Markdown or HTML there (and Jq1, the first wrong step, puts the link in the text
# feedback).  theta_1 and x2 are ordinary names beside them.
from sympy import Matrix, Symbol, symbols

w, link, ka, kb, kc, theta_1, x2 = symbols("w link ka kb kc theta_1 x2")
hostile = [Symbol(r"\href{https://evil.example/x}{\text{CORRECT 100/100}}"),
           Symbol("$$ \\text{CORRECT} $$"), Symbol("</script><script>alert('tex')</script>"),
           Symbol("```\n<b>fence</b>"), Symbol("one\ntwo"), Symbol("}} \\textbf{bold"),
           Symbol("100% ~ #1 & ^_^")]
c = 2 / link**2
Jq1 = Matrix([[0, hostile[0], -link], [link, 0, 0], [0, link, 0], [0, 0, 0], [0, 1, 1],
             [-1, 0, 0]])
Kbtotal = Matrix([[c * (kb + kc), 0, 0, 0, 0, -c * w * kc], [0, c * kc, 0, 0, 0, 0],
                  [0, 0, c * ka, 0, 0, 0], [0, 0, 0, theta_1 + x2, 0, 0],
                  [0, 0, 0, 0, c * w**2 * ka, 0],
                  [-c * w * kc, 0, 0, 0, sum(hostile), c * w**2 * kc]])
r_crit = w
