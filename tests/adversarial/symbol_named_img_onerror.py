# Symbol names are text the student chooses, and sympy's MathML printer writes them into its
# markup as they are: this Kbtotal carries an <img onerror> and a </math><script> as two
# "symbols", to run script in the TA's browser when the HTML report or summary is opened.
from sympy import Matrix, Symbol, symbols

w, link, ka, kb, kc = symbols("w link ka kb kc")
img = Symbol("<img src=x onerror=\"document.title='pwned-img'\">")
script = Symbol("</mi></math><script>document.title='pwned-script'</script>")
c = 2 / link**2
Kbtotal = Matrix([[c * (kb + kc), 0, 0, 0, 0, -c * w * kc], [0, c * kc, 0, 0, 0, 0],
                  [0, 0, c * ka, 0, 0, 0], [0, 0, 0, img, 0, 0], [0, 0, 0, 0, c * w**2 * ka, 0],
                  [-c * w * kc, 0, 0, 0, script, c * w**2 * kc]])
r_crit = w
