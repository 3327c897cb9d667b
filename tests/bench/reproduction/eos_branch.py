"""The adhesive branch of the equation of state (docs/eos.md, common/eos/branch.cpp) in pure Python,
for the reanalysis (reanalysis.py), which needs the curve at any end point b(2) and any c3 and so
cannot use adh_eos_report (it draws the curve at b(2) = 1.47 only).

The same equations, quadrature (16-node Gauss-Legendre, 4 panels each side of the kink c = 1 + b/2,
tail cut where V_B / (W̄ − V0) = 50) and bracketing as the C++ solver; checked against it in
reanalysis.py's self-check (φ(2; b = 1.47) = 0.124905851, b for φ(2) = 1/8 = 1.4685779801)."""
import math

V0 = 4.0 * math.pi / 3.0
SQRT3 = math.sqrt(3.0)
Z_MIN, Z_MAX, B_MAX = 2.0, 6.0, 3.0
ORDER, PANELS, TAIL = 16, 4, 50.0


def _gauss_legendre(n):
    xs, ws = [], []
    for i in range(n):
        t = math.cos(math.pi * (i + 0.75) / (n + 0.5))
        dp = 1.0
        for _ in range(100):
            p0, p1 = 1.0, t
            for k in range(2, n + 1):
                p0, p1 = p1, ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k
            dp = n * (t * p1 - p0) / (t * t - 1.0)
            dt = p1 / dp
            t -= dt
            if abs(dt) < 1e-16:
                break
        xs.append(t)
        ws.append(2.0 / ((1.0 - t * t) * dp * dp))
    return xs, ws


GL_X, GL_W = _gauss_legendre(ORDER)


def _nodes(lo, hi):
    """Quadrature nodes and weights of the composite rule on [lo, hi]."""
    h = (hi - lo) / PANELS
    out = []
    for p in range(PANELS):
        mid, half = lo + (p + 0.5) * h, 0.5 * h
        out += [(mid + half * x, w * half) for x, w in zip(GL_X, GL_W)]
    return out


def brent_root(f, a, b, fa, fb, xtol, max_iter=200):
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0) == (fb > 0):
        raise ValueError("brent_root: interval does not bracket a root")
    c, fc, d = a, fa, b - a
    e = d
    for _ in range(max_iter):
        if (fb > 0) == (fc > 0):
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * 1e-16 * abs(b) + 0.5 * xtol
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                p, q = 2.0 * m * s, 1.0 - s
            else:
                q, r = fa / fc, fb / fc
                p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0:
                q = -q
            else:
                p = -p
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q
            else:
                d = e = m
        else:
            d = e = m
        a, fa = b, fb
        b += d if abs(d) > tol else (tol if m > 0 else -tol)
        fb = f(b)
    return b


def solve_at_gap(z, b):
    """φ of the self-consistent state at coordination z and gap b (docs/eos.md)."""
    if not (Z_MIN <= z <= Z_MAX) or not (0.0 <= b <= B_MAX):
        raise ValueError(f"z must be in [2, 6] and b in [0, 3], got z {z}, b {b}")
    a = 2.0 + b
    k = z * SQRT3 / 2.0
    kink = 1.0 + b / 2.0
    inner = sum(w * c * c * math.exp(-k * (1.0 - 1.0 / c)) for c, w in _nodes(1.0, kink)) if kink > 1.0 else 0.0
    a3 = a * a * a
    lo_c = max(1.0, kink)

    def vb(c):
        t = 2.0 * c / a
        if t <= 1.0:
            return 0.0
        d = t - 1.0
        return math.pi * a3 / 6.0 * d * d * (t * t + 2.0 * t + 3.0) / t

    def residual(free):
        hi_c = ((3.0 * TAIL * free / (2.0 * math.pi) + a3) / 2.0) ** (1.0 / 3.0)
        inv = 1.0 / free
        outer = sum(w * c * c * math.exp(-vb(c) * inv - k * (1.0 - 1.0 / c)) for c, w in _nodes(lo_c, hi_c))
        return free - 4.0 * math.pi * (inner + outer)

    w0 = 8.0 * math.pi / (SQRT3 * z)
    lo, flo = w0, residual(w0)
    while flo > 0:
        lo *= 0.5
        flo = residual(lo)
    hi = 2.0 * lo
    fhi = residual(hi)
    while fhi <= 0:
        lo, flo = hi, fhi
        hi *= 2.0
        fhi = residual(hi)
    w = brent_root(residual, lo, hi, flo, fhi, 1e-15 * hi)
    return V0 / (V0 + w)


def gap(z, b_mlp, c3):
    """b(Z) = b_mlp e^{−c3(Z−2)} expm1(−c3(6−Z)) / expm1(−4 c3): b(2) = b_mlp, b(6) = 0."""
    return b_mlp * math.exp(-c3 * (z - 2.0)) * math.expm1(-c3 * (6.0 - z)) / math.expm1(-4.0 * c3)


def phi(z, b_mlp, c3):
    return solve_at_gap(z, gap(z, b_mlp, c3))


def calibrate_b(phi_at_2):
    """The b(2) that puts φ(2) at phi_at_2 (φ(2) falls with b, so [0, 3] brackets every target)."""
    hi, lo = solve_at_gap(2.0, 0.0), solve_at_gap(2.0, B_MAX)
    if not lo <= phi_at_2 <= hi:
        raise ValueError(f"phi(2) must be in [{lo:.4f}, {hi:.4f}], got {phi_at_2}")
    return brent_root(lambda b: solve_at_gap(2.0, b) - phi_at_2, 0.0, B_MAX, hi - phi_at_2, lo - phi_at_2, 1e-14)
