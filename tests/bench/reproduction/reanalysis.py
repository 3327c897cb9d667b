"""The reanalysis of the stored runs (issue 32 §2; no new runs): the paper's gravity envelope, φ and Z
against the two numbers dimensional analysis leaves (Ad and a0/R), and the equation of state's end
point with its shape uncertainty. report.py calls it and writes what it finds into
docs/reproduction.md and docs/reproduction-reanalysis.md; the functions here only compute.

- Envelope: the paper keeps gravity below 3 % of the impact speed over its inlet height H = 10 r_p.
  A run is inside when the effect gravity would have had there, sqrt(1 + 2 g H / U0²) − 1 (the engine's
  own prediction, which it reports as `gravity_effect_predicted` when gravity is on), is below 3 %;
  the runs the campaign ran with gravity off because that effect was 3 % or more are outside.
- a0/R: the JKR contact radius at zero load over the pair radius R = r_p / 2, as the engine computes it
  for the run (`model.zero_load_radius_m` of its result, the same as `adhpackd run --estimate` gives).
  With the project's sticking speed v_c, U0/v_c ≈ 1.32 / (√Ad · a0/R), so (ln Ad, ln a0/R) and
  (ln Ad, ln U0/v_c) are the same two coordinates.
- Fits: least squares by the normal equations, solved by Gaussian elimination with partial pivoting
  on centred, scaled columns (a handful of parameters; nothing but the standard library). The smooth
  fit is the project's own Gaussian process (common/predict/gp.hpp, the one behind POST /v1/predict),
  run through the build's `adh_map_gp` tool (tests/bench/reproduction/map_gp.cpp).
"""
import json
import math
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign  # noqa: E402
import eos_branch  # noqa: E402

GRAVITY_LIMIT = campaign.GRAVITY_LIMIT
PHI_MLP, PHI_BALLISTIC = 0.125, 0.15  # the paper's MLP end point; hit-and-stick ballistic deposition
Z_SINGLE_VALUED = 3.8  # below it φ(Z) is one curve in these runs; at and above it, Z ≈ 4 at every φ 0.37–0.58
LR_CHI2_1_95 = 3.841  # the 95 % point of χ² with one degree of freedom
LR_BOUNDARY_95 = 2.706  # the 95 % point of ½χ²₀ + ½χ²₁: a variance tested against zero, on its boundary


# ---------------------------------------------------------------- the two numbers and the envelope
def a0_over_r(result, radius_um):
    """The engine's JKR zero-load contact radius over the pair radius R = r_p / 2, or None."""
    a0 = (((result or {}).get("model") or {}).get("zero_load_radius_m"))
    return a0 / (radius_um * 1e-6 / 2.0) if a0 else None


def predicted_gravity_effect(result, spec):
    """The effect gravity would have on the impact speed over the inlet height had it been on (the
    engine's formula, docs/physics.md; campaign.gravity_effect), for gravity on or off alike."""
    u0 = (result or {}).get("velocity_m_s")
    if not u0:
        return None
    h = ((spec or {}).get("deposition") or {}).get("inlet_height_radii", campaign.INLET_HEIGHT_RADII)
    return campaign.gravity_effect(u0, spec["particles"]["radius_um"], h)


def in_envelope(x, measured=False):
    """Inside the paper's envelope: the predicted effect below 3 %; with measured, also the measured
    effect of a run that had gravity on (it runs 1.1–1.6 times the prediction: the bed's surface is
    rough and the inlet rises with it)."""
    g = x.get("g_pred")
    if g is None or g >= GRAVITY_LIMIT:
        return False
    return not (measured and x.get("gravity") and x.get("g_eff") is not None and x["g_eff"] >= GRAVITY_LIMIT)


def ad_limit(radius_um, w_mJ, height_radii=campaign.INLET_HEIGHT_RADII, rho=campaign.RHO):
    """The highest Ad inside the envelope for (r_p, w): sqrt(1 + 2 g H / U0²) − 1 = 3 % with
    U0² = w / (2 ρ Ad r_p), H = height_radii r_p."""
    k = (1.0 + GRAVITY_LIMIT) ** 2 - 1.0  # 2 g H / U0² at the limit
    r = radius_um * 1e-6
    return w_mJ * 1e-3 * k / (4.0 * rho * campaign.G * height_radii * r * r)


Z0_NM = 0.4  # the schema's default equilibrium separation z0 (material.equilibrium_separation_nm)
JKR_MIN_TABOR = 1.0  # the paper's spheres are in the JKR regime: Tabor parameter above 1


def tabor_parameter(spec):
    """μ_T = (R w² / (E*² z0³))^(1/3), R = r_p / 2, E* = E / (2 (1 − ν²)) (docs/physics.md (2.10), the
    engine's formula), from a spec with the schema's defaults for what it leaves out."""
    m = spec.get("material") or {}
    w = m.get("work_of_adhesion_mJ_m2", 30.0) * 1e-3
    if w <= 0:
        return None
    nu = m.get("poisson_ratio", 0.33)
    e_star = m.get("youngs_modulus_Pa", 1e10) / (2.0 * (1.0 - nu * nu))
    z0 = m.get("equilibrium_separation_nm", Z0_NM) * 1e-9
    r = spec["particles"]["radius_um"] * 1e-6 / 2.0
    return (r * w * w / (e_star * e_star * z0 ** 3)) ** (1.0 / 3.0)


def in_jkr(x):
    return x.get("tabor") is not None and x["tabor"] >= JKR_MIN_TABOR


def lowest_reachable_a0r(ad, r_max_um=50.0, w_max_mJ=30.0, height_radii=campaign.INLET_HEIGHT_RADII, rho=campaign.RHO):
    """The smallest a0/R any run at this Ad can have inside both the gravity envelope and the JKR
    regime, over the paper's r_p ≤ 50 µm and w ≤ 30 mJ/m² and any E. At μ_T = 1 (the stiffest E JKR
    allows) a0/R = (9π/2)^(1/3) (z0/R)^(1/2) whatever w, so the largest sphere the envelope admits at
    this Ad (with the largest w, ad_limit ∝ w / r_p²) sets the bound."""
    k = (1.0 + GRAVITY_LIMIT) ** 2 - 1.0
    r_um = min(r_max_um, 1e6 * math.sqrt(w_max_mJ * 1e-3 * k / (4.0 * rho * campaign.G * height_radii * ad)))
    return (4.5 * math.pi) ** (1.0 / 3.0) * math.sqrt(Z0_NM * 1e-9 / (r_um * 1e-6 / 2.0))


def envelope_table(rows, ads=campaign.CAMPAIGN_ADS):
    """Per (r_p, w) of the rows: the highest Ad inside the envelope and which of `ads` are inside."""
    out = []
    for r, w in sorted({(x["r"], x["w"]) for x in rows if x.get("w")}):
        lim = ad_limit(r, w)
        out.append((r, w, lim, [a for a in ads if a <= lim]))
    return out


# ---------------------------------------------------------------- seed scatter
def spec_key(x):
    """Everything that defines a run but its seed."""
    return (x["r"], x["w"], x["E"], x["ad"], x.get("preset"), x.get("phi_in"), x.get("box"), x.get("n"),
            x.get("mu"), x.get("gravity"))


def pooled_sd(rows, field):
    """The seed scatter: the pooled standard deviation of `field` over the specs run with two or more
    seeds, sqrt(Σ Σ (v − mean)² / Σ (n − 1)), and the degrees of freedom it rests on."""
    groups = {}
    for x in rows:
        groups.setdefault(spec_key(x), []).append(x[field])
    ss, dof = 0.0, 0
    for v in groups.values():
        if len(v) >= 2:
            m = statistics.fmean(v)
            ss += sum((a - m) ** 2 for a in v)
            dof += len(v) - 1
    return (math.sqrt(ss / dof), dof) if dof else (None, 0)


# ---------------------------------------------------------------- least squares
def solve(a, b):
    """a x = b by Gaussian elimination with partial pivoting (a square, small)."""
    n = len(a)
    m = [list(row) + [bb] for row, bb in zip(a, b)]
    for col in range(n):
        piv = max(range(col, n), key=lambda i: abs(m[i][col]))
        if abs(m[piv][col]) < 1e-300:
            raise ValueError("singular normal equations")
        m[col], m[piv] = m[piv], m[col]
        for i in range(col + 1, n):
            f = m[i][col] / m[col][col]
            if f:
                for j in range(col, n + 1):
                    m[i][j] -= f * m[col][j]
    x = [0.0] * n
    for i in reversed(range(n)):
        x[i] = (m[i][n] - sum(m[i][j] * x[j] for j in range(i + 1, n))) / m[i][i]
    return x


def lstsq(rows_x, y):
    """Coefficients minimising Σ (y − X c)² by the normal equations, returned for the columns as given.
    For conditioning every column is scaled to unit spread and, where X has a constant column, the
    others are centred too (the shift goes back into the constant's coefficient); without a constant
    column nothing is centred, since that would add an intercept the model does not have."""
    p = len(rows_x[0])
    cols = list(zip(*rows_x))
    const = next((i for i, c in enumerate(cols) if max(c) == min(c) and c[0] != 0.0), None)
    shift, scale = [], []
    for i, c in enumerate(cols):
        if i == const:
            shift.append(0.0)
            scale.append(c[0])
        else:
            m = statistics.fmean(c) if const is not None else 0.0
            s = math.sqrt(statistics.fmean((v - m) ** 2 for v in c))
            shift.append(m)
            scale.append(s if s > 0 else 1.0)
    xs = [[(v - shift[i]) / scale[i] for i, v in enumerate(r)] for r in rows_x]
    ata = [[sum(r[i] * r[j] for r in xs) for j in range(p)] for i in range(p)]
    aty = [sum(r[i] * yy for r, yy in zip(xs, y)) for i in range(p)]
    c = solve(ata, aty)
    coef = [c[i] / scale[i] for i in range(p)]
    if const is not None:
        coef[const] -= sum(coef[i] * shift[i] for i in range(p) if i != const)
    return coef


def predict(coef, xrow):
    return sum(c * v for c, v in zip(coef, xrow))


# The fits of φ and Z: x = ln Ad, y = ln a0/R, u = ln U0/v_c (u = ln 1.31 − x/2 − y, so a polynomial of
# total degree d in (x, y) is one in (x, u)). Every form tried is listed here and reported, whatever it gave.
MODELS = (
    ("ln Ad alone", "cubic in ln Ad", lambda x, y, u: [1.0, x, x * x, x ** 3]),
    ("ln U0/v_c alone", "cubic in ln U0/v_c", lambda x, y, u: [1.0, u, u * u, u ** 3]),
    ("ln U0/v_c alone, quintic", "quintic in ln U0/v_c", lambda x, y, u: [1.0, u, u * u, u ** 3, u ** 4, u ** 5]),
    ("ln Ad + ln a0/R, additive", "cubic in ln Ad plus c · ln a0/R", lambda x, y, u: [1.0, x, x * x, x ** 3, y]),
    ("ln Ad, ln a0/R", "cubic in ln Ad, each coefficient linear in ln a0/R",
     lambda x, y, u: [1.0, x, x * x, x ** 3, y, x * y, x * x * y, x ** 3 * y]),
    ("ln U0/v_c, ln Ad", "cubic in ln U0/v_c, each coefficient linear in ln Ad",
     lambda x, y, u: [1.0, u, u * u, u ** 3, x, x * u, x * u * u, x * u ** 3]),
    ("ln Ad, ln a0/R, full cubic", "every term of total degree ≤ 3 in (ln Ad, ln a0/R)",
     lambda x, y, u: [1.0, x, y, x * x, x * y, y * y, x ** 3, x * x * y, x * y * y, y ** 3]),
    ("ln Ad, ln a0/R, quadratic in ln a0/R", "cubic in ln Ad, each coefficient quadratic in ln a0/R",
     lambda x, y, u: [1.0, x, x * x, x ** 3, y, x * y, x * x * y, x ** 3 * y, y * y, x * y * y, x * x * y * y, x ** 3 * y * y]),
)
ONE_NUMBER = ("ln Ad alone", "ln U0/v_c alone")


def coordinates(x):
    return math.log(x["ad"]), math.log(x["a0R"]), math.log(x["u_vc"])


def fit_model(rows, field, features):
    """In-sample and leave-one-(r_p, w, E)-group-out residuals of one model for one field."""
    X = [features(*coordinates(x)) for x in rows]
    y = [x[field] for x in rows]
    coef = lstsq(X, y)
    res = [yy - predict(coef, xr) for xr, yy in zip(X, y)]
    p = len(X[0])
    groups = sorted({group_of(x) for x in rows})
    logo, worst = [], (None, 0.0)
    for g in groups:
        train = [i for i, x in enumerate(rows) if group_of(x) != g]
        test = [i for i, x in enumerate(rows) if group_of(x) == g]
        if len(train) <= p:
            continue
        try:
            c = lstsq([X[i] for i in train], [y[i] for i in train])
        except ValueError:
            continue
        errs = [y[i] - predict(c, X[i]) for i in test]
        logo += errs
        rms_g = math.sqrt(statistics.fmean(e * e for e in errs))
        if rms_g > worst[1]:
            worst = (g, rms_g)
    n = len(y)
    return {"n": n, "p": p, "coef": coef,
            "rms": math.sqrt(sum(r * r for r in res) / n),
            "rms_dof": math.sqrt(sum(r * r for r in res) / (n - p)) if n > p else None,
            "logo_rms": math.sqrt(statistics.fmean(e * e for e in logo)) if logo else None,
            "logo_worst": worst}


def group_of(x):
    return (x["r"], x["w"], x["E"])


def map_fits(rows):
    """Every model of MODELS for φ and for Z over the rows, with the seed scatter beside them."""
    out = {"n": len(rows), "groups": len({group_of(x) for x in rows})}
    for field in ("phi", "z"):
        out[field] = {"seed_sd": pooled_sd(rows, field),
                      "models": [(name, desc, fit_model(rows, field, f)) for name, desc, f in MODELS]}
    return out


# The smooth fit: a Gaussian process over two coordinates, each run's noise floored at the seed
# scatter, with τ the scatter the coordinates leave beyond it (fitted by marginal likelihood). The map
# is "within the seed scatter" when τ = 0 is not rejected: the likelihood ratio of the fitted τ against
# τ = 0 stays under the 95 % point of its boundary distribution. Then each run's leave-one-out error is
# its seed noise plus the surface's own uncertainty there, which more runs shrink; a τ > 0 is a part no
# number of runs at these two coordinates removes.
GP_COORDINATES = (
    ("ln Ad, ln a0/R", lambda x: [math.log(x["ad"]), math.log(x["a0R"])]),
    ("ln Ad_eff, ln a0/R", lambda x: [math.log(x["ad_eff"] or x["ad"]), math.log(x["a0R"])]),
)


def gp_fit(tool, rows, field, coords):
    """The GP of `field` over `coords` (a function of a run): in-sample, leave-one-out and leave-one-
    (r_p, w, E)-group-out RMS, τ and its likelihood ratio, as adh_map_gp prints them."""
    sd = pooled_sd(rows, field)[0]
    if not sd or len(rows) < 12:
        return None
    inp = {"x": [coords(x) for x in rows], "y": [x[field] for x in rows], "seed_sd": sd,
           "groups": [repr(group_of(x)) for x in rows]}
    out = subprocess.run([tool], input=json.dumps(inp), capture_output=True, text=True)
    if out.returncode:
        raise RuntimeError(f"{tool}: {out.stderr.strip()}")
    g = json.loads(out.stdout)
    g["seed_sd"] = sd
    g["within_seed_scatter"] = g["likelihood_ratio_tau"] < LR_BOUNDARY_95
    return g


def gp_fits(tool, rows):
    """Every coordinate pair of GP_COORDINATES for φ and for Z."""
    if not os.access(tool, os.X_OK):
        raise RuntimeError(f"{tool} is not built: cmake --build build --target adh_map_gp")
    return {field: [(name, gp_fit(tool, rows, field, f)) for name, f in GP_COORDINATES] for field in ("phi", "z")}


def fit_rows(rows, ad_min=1.0):
    """The runs the map fits use: settled, valid, at Ad ≥ ad_min, with a0/R and U0/v_c known."""
    return [x for x in rows if x["settled"] and x["valid"] and x["phi"] is not None and x["z"] is not None
            and x["ad"] and x["ad"] >= ad_min * 0.999 and x.get("a0R") and x.get("u_vc")]


# ---------------------------------------------------------------- the equation of state's end point
class EosTable:
    """φ(Z_i, b) of the project's adhesive branch at each run's Z on a grid of the gap b, interpolated
    by four-point Lagrange, so the fits of (b(2), c3) cost no new solves. The grid is uniform in √b:
    φ is not smooth in b at b = 0 (a uniform grid in b is 1.6e-5 off there), it is in √b (61 nodes:
    under 1e-6 everywhere, checked in self_check)."""
    NODES = 61

    def __init__(self, zs):
        self.h = math.sqrt(eos_branch.B_MAX) / (self.NODES - 1)
        self.tab = {z: [eos_branch.solve_at_gap(z, min((k * self.h) ** 2, eos_branch.B_MAX)) for k in range(self.NODES)]
                    for z in set(zs)}

    def phi(self, z, b):
        t = self.tab[z]
        s = math.sqrt(b) / self.h
        k = min(max(int(s) - 1, 0), self.NODES - 4)
        f = s - k
        # Lagrange on nodes k .. k+3 at offset f from node k
        l0 = -(f - 1) * (f - 2) * (f - 3) / 6.0
        l1 = f * (f - 2) * (f - 3) / 2.0
        l2 = -f * (f - 1) * (f - 3) / 2.0
        l3 = f * (f - 1) * (f - 2) / 6.0
        return l0 * t[k] + l1 * t[k + 1] + l2 * t[k + 2] + l3 * t[k + 3]

    def ssr(self, pts, b_mlp, c3):
        return sum((self.phi(z, eos_branch.gap(z, b_mlp, c3)) - p) ** 2 for z, p in pts)


def golden_min(f, lo, hi, tol=1e-7):
    """The minimiser of a unimodal f on [lo, hi] by golden-section search, and f there."""
    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo, hi
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    while b - a > tol * max(1.0, abs(a) + abs(b)):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    x = (a + b) / 2.0
    return x, f(x)


def scan_then_golden(f, lo, hi, n=25, log=True):
    """A scan (log-spaced if log) picks the basin, golden section polishes it."""
    grid = [lo * (hi / lo) ** (i / (n - 1)) if log else lo + (hi - lo) * i / (n - 1) for i in range(n)]
    vals = [f(v) for v in grid]
    k = min(range(n), key=lambda i: vals[i])
    return golden_min(f, grid[max(k - 1, 0)], grid[min(k + 1, n - 1)])


def eos_fit(table, pts, b_mlp=None):
    """Least squares in φ of the adhesive branch: c3 alone with b(2) held (b_mlp given), or b(2) and c3
    together (b_mlp None; the profile over b(2), c3 refitted at each). Returns b(2), c3, SSR, φ(2)."""
    def best_c3(b):
        return scan_then_golden(lambda c3: table.ssr(pts, b, c3), 0.05, 10.0)

    if b_mlp is not None:
        c3, ssr = best_c3(b_mlp)
        # the standard error as the C++ fit has it: sqrt(SSR / (n − 1) / Σ (∂φ_i/∂c3)²), central differences
        h = 1e-4 * c3
        jj = sum(((table.phi(z, eos_branch.gap(z, b_mlp, c3 + h)) - table.phi(z, eos_branch.gap(z, b_mlp, c3 - h)))
                  / (2 * h)) ** 2 for z, _ in pts)
        se = math.sqrt(ssr / (len(pts) - 1) / jj) if len(pts) > 1 and jj > 0 else None
        return {"b": b_mlp, "c3": c3, "c3_se": se, "ssr": ssr, "k": 1, "n": len(pts)}
    profile = {}

    def prof(b):
        if b not in profile:
            profile[b] = best_c3(b)
        return profile[b][1]

    b, ssr = scan_then_golden(prof, 0.0, eos_branch.B_MAX, n=16, log=False)
    return {"b": b, "c3": profile[b][0] if b in profile else best_c3(b)[0], "ssr": ssr, "k": 2, "profile": prof}


def polynomial_fit(pts, degree, phi_at_2=None):
    """φ = φ(2) + Σ_k a_k (Z − 2)^k, k = 1 .. degree, with φ(2) held or fitted."""
    if phi_at_2 is None:
        X = [[1.0] + [(z - 2.0) ** k for k in range(1, degree + 1)] for z, _ in pts]
        y = [p for _, p in pts]
    else:
        X = [[(z - 2.0) ** k for k in range(1, degree + 1)] for z, _ in pts]
        y = [p - phi_at_2 for _, p in pts]
    coef = lstsq(X, y)
    ssr = sum((yy - predict(coef, xr)) ** 2 for xr, yy in zip(X, y))
    return {"phi2": coef[0] if phi_at_2 is None else phi_at_2, "slopes": coef[1:] if phi_at_2 is None else coef,
            "ssr": ssr, "k": degree + (1 if phi_at_2 is None else 0)}


def lr_p_value(lr):
    """P(χ²₁ > lr)."""
    return math.erfc(math.sqrt(max(lr, 0.0) / 2.0))


def end_point_test(pts, table, b_ends, form):
    """The two end points, MLP (2, 1/8) and ballistic (2, 0.15), each held in one curve form, fitted to
    the same runs, and the form with the end point free. Gaussian errors of one unknown variance:
    −2 ln L = n ln(SSR / n) + const, so ΔAIC = ΔBIC = n ln(SSR_MLP / SSR_ballistic) between the two
    held fits (the same parameter count), and each held fit against the free one is a likelihood
    ratio n ln(SSR_held / SSR_free), χ² with one degree of freedom if that end point is right."""
    n = len(pts)
    if form == "eos":
        held = {name: eos_fit(table, pts, b) for name, b in b_ends.items()}
        free = eos_fit(table, pts)
        free["phi2"] = eos_branch.solve_at_gap(2.0, free["b"])
        band = eos_band(free, n)
        for h, phi2 in zip(held.values(), (PHI_MLP, PHI_BALLISTIC)):
            h["phi2"] = phi2
    else:
        degree = {"quadratic": 2, "cubic": 3}[form]
        held = {"mlp": polynomial_fit(pts, degree, PHI_MLP), "ballistic": polynomial_fit(pts, degree, PHI_BALLISTIC)}
        free = polynomial_fit(pts, degree)
        band = polynomial_band(pts, degree, free)
    daic = n * math.log(held["mlp"]["ssr"] / held["ballistic"]["ssr"])
    lr = {k: n * math.log(h["ssr"] / free["ssr"]) for k, h in held.items()}
    return {"n": n, "form": form, "held": held, "free": free, "band": band, "daic": daic, "lr": lr,
            "p": {k: lr_p_value(v) for k, v in lr.items()}}


def eos_band(free, n):
    """The 95 % profile-likelihood band of φ(2) with b(2) free: the b(2) whose best SSR stays within
    n ln(SSR / SSR_min) ≤ 3.84, bisected on each side of the best b(2); φ(2) falls with b(2)."""
    prof, b0, s0 = free["profile"], free["b"], free["ssr"]

    def over(b):
        return n * math.log(prof(b) / s0) - LR_CHI2_1_95

    ends = []
    for edge in (0.0, eos_branch.B_MAX):
        if over(edge) <= 0:
            ends.append((edge, False))  # unbounded on that side
            continue
        lo, hi = b0, edge
        for _ in range(30):
            mid = (lo + hi) / 2.0
            if over(mid) > 0:
                hi = mid
            else:
                lo = mid
        ends.append(((lo + hi) / 2.0, True))
    (b_lo, ok_lo), (b_hi, ok_hi) = ends
    return {"phi_low": eos_branch.solve_at_gap(2.0, b_hi), "phi_high": eos_branch.solve_at_gap(2.0, b_lo),
            "bounded": ok_lo and ok_hi}


def polynomial_band(pts, degree, free):
    """The 95 % likelihood-ratio band of the fitted φ(2) of a polynomial form (φ(2) held on a grid)."""
    n, s0 = len(pts), free["ssr"]

    def over(v):
        return n * math.log(polynomial_fit(pts, degree, v)["ssr"] / s0) - LR_CHI2_1_95

    ends = []
    for edge in (free["phi2"] - 0.5, free["phi2"] + 0.5):
        lo, hi = free["phi2"], edge
        for _ in range(40):
            mid = (lo + hi) / 2.0
            if over(mid) > 0:
                hi = mid
            else:
                lo = mid
        ends.append((lo + hi) / 2.0)
    return {"phi_low": ends[0], "phi_high": ends[1], "bounded": True}


def eos_points(rows):
    """(Z, φ) of the runs the equation of state is fitted to."""
    return [(x["z"], x["phi"]) for x in rows if 2.0 <= x["z"] <= 6.0]


def eos_analysis(rows, forms=("eos", "quadratic", "cubic"), logo=True, c3_cuts=(3.7, 3.9)):
    """The end-point test on the runs and on their single-valued part (Z < 3.8) in each curve form, the
    same leaving one (r_p, w) group out at a time (logo), and c3 of the project's fit (b(2) = 1.47) on
    each; c3 also with the cut at each of c3_cuts, to show how much the cut's place moves it."""
    b_ends = {"mlp": eos_branch.calibrate_b(PHI_MLP), "ballistic": eos_branch.calibrate_b(PHI_BALLISTIC)}
    table = EosTable([x["z"] for x in rows if 2.0 <= x["z"] <= 6.0])
    subsets = {"all": rows, "single-valued": [x for x in rows if x["z"] < Z_SINGLE_VALUED]}
    groups = sorted({(x["r"], x["w"]) for x in rows})
    out = {"b_ends": b_ends, "subsets": {}, "logo": {}, "n_groups": len(groups), "c3_cuts": {}}
    for name, sub in subsets.items():
        out["subsets"][name] = one_eos_set(table, eos_points(sub), b_ends, forms)
        if logo:
            out["logo"][name] = {g: one_eos_set(table, eos_points([x for x in sub if (x["r"], x["w"]) != g]), b_ends, forms)
                                 for g in groups}
    for cut in c3_cuts:
        out["c3_cuts"][cut] = eos_fit(table, eos_points([x for x in rows if x["z"] < cut]), 1.47)
    return out


def one_eos_set(table, pts, b_ends, forms):
    d = {f: end_point_test(pts, table, b_ends, f) for f in forms}
    d["c3_at_147"] = eos_fit(table, pts, 1.47)
    return d


def preference(daic, margin=2.0):
    """Which end point an information criterion prefers: ΔAIC = AIC(MLP) − AIC(ballistic)."""
    return "MLP" if daic < -margin else "ballistic" if daic > margin else "neither"


def end_point_verdict(analysis):
    """The end point preferred in every curve form and in both treatments of the Z ≈ 4 runs, or not decided."""
    prefs = [preference(t["daic"]) for sub in analysis["subsets"].values() for f, t in sub.items() if f != "c3_at_147"]
    if all(p == "MLP" for p in prefs):
        return "MLP preferred"
    if all(p == "ballistic" for p in prefs):
        return "ballistic preferred"
    return "not decided"


def c3_verdict(fit, paper=1.0, z_sigma=1.96, max_rel=0.25):
    """The C++ check's rule (common/eos/fit.cpp): consistent when |c3 − 1| ≤ 1.96 σ with σ ≤ 25 %,
    differs when beyond 1.96 σ."""
    if not fit.get("c3_se"):
        return "not established"
    dev = (fit["c3"] - paper) / fit["c3_se"]
    if abs(dev) > z_sigma:
        return "differs"
    return "consistent" if fit["c3_se"] <= max_rel * paper else "not established"


def multivalued(rows, z_lo=Z_SINGLE_VALUED):
    """The runs at Z ≥ z_lo: their φ span and how φ goes with ln a0/R there (Pearson r and slope)."""
    xs = [x for x in rows if x["z"] >= z_lo and x.get("a0R")]
    if len(xs) < 3 or len({x["a0R"] for x in xs}) < 2:
        return None
    a = [math.log(x["a0R"]) for x in xs]
    p = [x["phi"] for x in xs]
    ma, mp = statistics.fmean(a), statistics.fmean(p)
    sxy = sum((u - ma) * (v - mp) for u, v in zip(a, p))
    sxx = sum((u - ma) ** 2 for u in a)
    syy = sum((v - mp) ** 2 for v in p)
    return {"n": len(xs), "phi_min": min(p), "phi_max": max(p), "z_min": min(x["z"] for x in xs),
            "z_max": max(x["z"] for x in xs), "r": sxy / math.sqrt(sxx * syy) if sxx > 0 and syy > 0 else None,
            "slope": sxy / sxx if sxx > 0 else None}


def self_check():
    """The Python branch against the C++ library's published numbers (docs/eos.md) and the table's
    interpolation against the exact solve; raises if either is off."""
    p = eos_branch.solve_at_gap(2.0, 1.47)
    if abs(p - 0.124905851) > 1e-9:
        raise AssertionError(f"phi(2; 1.47) = {p}, docs/eos.md has 0.124905851")
    b = eos_branch.calibrate_b(0.125)
    if abs(b - 1.4685779801) > 1e-8:
        raise AssertionError(f"b for phi(2) = 1/8 is {b}, docs/eos.md has 1.4685779801")
    zs = [2.2, 2.9, 3.55, 4.05]
    t = EosTable(zs)
    worst = max(abs(t.phi(z, bb) - eos_branch.solve_at_gap(z, bb)) for z in zs for bb in (0.0005, 0.013, 0.07, 0.71, 1.139, 1.4686, 2.333, 2.99))
    if worst > 1e-6:
        raise AssertionError(f"the interpolated table is {worst:.1e} off the exact solve")
    return worst
