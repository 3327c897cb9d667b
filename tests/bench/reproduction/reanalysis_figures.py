"""Figures of the reanalysis (reanalysis.py), drawn with svg.py: fig. 2 against Ad coloured by a0/R, the
(Ad, a0/R) map of the stored runs, and the equation of state's two end points on the same runs. Every
figure checks that each point it draws lies inside its axes (inside_or_raise)."""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import eos_branch  # noqa: E402
import reanalysis  # noqa: E402
import svg  # noqa: E402

RADIUS_MARKER = {1.0: "circle", 5.0: "square", 10.0: "triangle", 50.0: "diamond"}
# A sequential palette (dark blue to yellow), interpolated in RGB.
PALETTE = ["#30123b", "#4145ab", "#2e7de0", "#1bcfd4", "#62fc6b", "#d2e935", "#fe9b2d", "#c42503"]


def colour(t):
    """The palette at t in [0, 1] (clamped)."""
    t = min(max(t, 0.0), 1.0) * (len(PALETTE) - 1)
    k = min(int(t), len(PALETTE) - 2)
    f = t - k
    a, b = PALETTE[k], PALETTE[k + 1]
    rgb = [round(int(a[i:i + 2], 16) * (1 - f) + int(b[i:i + 2], 16) * f) for i in (1, 3, 5)]
    return "#" + "".join(f"{v:02x}" for v in rgb)


def log_range(values, pad=2.0):
    """An axis range on a log scale that holds every value strictly inside: min / pad to max · pad."""
    vs = [v for v in values if v and v > 0]
    return min(vs) / pad, max(vs) * pad


def decades(lo, hi):
    """The powers of ten inside [lo, hi]."""
    return [10.0 ** k for k in range(math.ceil(math.log10(lo) - 1e-9), math.floor(math.log10(hi) + 1e-9) + 1)]


def inside_or_raise(ax, pts, what):
    """Every (x, y) inside the axes' ranges, or a ValueError naming the first outside."""
    (x0, x1), (y0, y1) = ax.xr, ax.yr
    for x, y in pts:
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            raise ValueError(f"{what}: point ({x:g}, {y:g}) lies outside the axes {ax.xr} × {ax.yr}")


def colourbar(x0, y0, lo, hi, label, ticks, log=True, width=14, height=200):
    """A vertical colour bar for values lo..hi (log scale if log) with its ticks and label."""
    out, n = [], 40
    for k in range(n):
        out.append(f'<rect x="{x0}" y="{y0 + height * (n - 1 - k) / n:.1f}" width="{width}" height="{height / n + 0.6:.1f}" '
                   f'fill="{colour((k + 0.5) / n)}" stroke="none"/>')
    out.append(f'<rect x="{x0}" y="{y0}" width="{width}" height="{height}" fill="none" stroke="black"/>')
    for t in ticks:
        f = (math.log(t / lo) / math.log(hi / lo)) if log else (t - lo) / (hi - lo)
        y = y0 + height * (1 - f)
        out.append(f'<line x1="{x0 + width}" y1="{y:.1f}" x2="{x0 + width + 4}" y2="{y:.1f}" stroke="black"/>')
        out.append(f'<text x="{x0 + width + 7}" y="{y + 4:.1f}" font-size="11">{t:g}</text>')
    out.append(f'<text x="{x0 - 4}" y="{y0 - 10}" font-size="12">{label}</text>')
    return out


def shape_legend(x0, y0):
    out = []
    for k, (r, shape) in enumerate(RADIUS_MARKER.items()):
        out.append(svg.marker(shape, x0, y0 + 16 * k, 4.5, "white", "black"))
        out.append(f'<text x="{x0 + 12}" y="{y0 + 4 + 16 * k}" font-size="12">r_p = {r:g} µm</text>')
    return out


def a0r_scale(rows):
    lo, hi = log_range([x["a0R"] for x in rows], pad=1.15)
    return lo, hi, (lambda v: math.log(v / lo) / math.log(hi / lo))


def fig2_by_a0r_svg(rows, path):
    """φ against Ad as the paper draws it, every run coloured by its a0/R (markers per r_p; open: outside
    the gravity envelope), and Z against Ad beside it."""
    pts = [x for x in rows if x["phi"] is not None and x["valid"] and x["settled"] and x["ad"] and x.get("a0R")]
    if not pts:
        return False
    xr = log_range([x["ad"] for x in pts])
    lo, hi, t = a0r_scale(pts)
    body = []
    for k, (field, label, yr, yticks) in enumerate((("phi", "φ", (0.0, 0.7), [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]),
                                                    ("z", "Z", (1.5, 7.0), [2, 3, 4, 5, 6, 7]))):
        ax = svg.Axes(80 + 440 * k, 40, 360, 320, xr, yr, xlog=True)
        ax.frame("Ad (nominal)", label, decades(*xr), yticks)
        inside_or_raise(ax, [(x["ad"], x[field]) for x in pts], "fig. 2 by a0/R")
        if field == "phi":
            ax.point(96, 0.154, "down", "black", filled=False, size=6, yerr=0.03)
        for x in sorted(pts, key=lambda x: x["a0R"]):
            c = colour(t(x["a0R"]))
            ax.point(x["ad"], x[field], RADIUS_MARKER.get(x["r"], "circle"), c, filled=reanalysis.in_envelope(x), size=4)
        body += ax.out
    ticks = [v for v in (0.01, 0.02, 0.05, 0.1, 0.2) if lo <= v <= hi]
    body += colourbar(930, 60, lo, hi, "a0/R", ticks)
    body += shape_legend(100, 420)
    body += ['<text x="260" y="424" font-size="12">filled: inside the gravity envelope (g H / U0² effect &lt; 3 %); open: outside it</text>',
             '<text x="260" y="440" font-size="12">open triangle down: the paper, φ = 0.154 ± 0.03 at Ad = 96</text>',
             '<text x="260" y="456" font-size="12">E = 1e10 Pa, and 1e8, 1e9 Pa (5 µm, 1 µm) from the stiffness set</text>']
    with open(path, "w") as f:
        f.write(svg.document(1000, 500, body))
    return True


def map_svg(rows, path):
    """The (Ad, a0/R) map: each stored (r_p, w, E, Ad) cell at its place, coloured by its seed-mean φ, filled
    inside the gravity envelope and the JKR regime; the lines of equal U0/v_c; and the lowest a0/R a run
    can have inside both (reanalysis.lowest_reachable_a0r): the paper's spheres cannot lie below it."""
    cells = {}
    for x in rows:
        if x["phi"] is not None and x["valid"] and x["settled"] and x["ad"] and x.get("a0R"):
            cells.setdefault((x["r"], x["w"], x["E"], x["ad"]), []).append(x)
    if not cells:
        return False
    allx = [k[3] for k in cells]
    ally = [v[0]["a0R"] for v in cells.values()]
    xr, yr = log_range(allx), log_range(ally, pad=1.5)
    ax = svg.Axes(90, 40, 560, 400, xr, yr, xlog=True)
    # a log y axis: svg.Axes has log x only, so y is drawn in log10 units
    ax.yr = (math.log10(yr[0]), math.log10(yr[1]))
    yt = [v for v in (0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5) if yr[0] <= v <= yr[1]]
    ax.frame("Ad (nominal)", "a0/R (JKR contact radius at zero load over R = r_p / 2)", decades(*xr), [math.log10(v) for v in yt])
    ax.out = [relabel(o, yt) for o in ax.out]  # the y ticks were drawn in log10 units: write their values
    inside_or_raise(ax, [(k[3], math.log10(v[0]["a0R"])) for k, v in cells.items()], "the (Ad, a0/R) map")
    k_uvc = statistics_median([x["u_vc"] * math.sqrt(x["ad"]) * x["a0R"] for v in cells.values() for x in v if x.get("u_vc")])
    for u in (1, 3, 10, 30, 100):
        line = [(a, math.log10(k_uvc / (math.sqrt(a) * u))) for a in (xr[0] * 1.0001, xr[1] / 1.0001)]
        line = clip_line(line, ax)
        if line:
            ax.polyline(line, "#999999", 1, dash="4 3")
            (xa, ya), (xb, yb) = line
            ax.out.append(f'<text x="{ax.X(xb) - 4:.1f}" y="{ax.Y(yb) - 4:.1f}" text-anchor="end" font-size="10" '
                          f'fill="#777777">U0/v_c = {u:g}</text>')
    edge = [(a, math.log10(reanalysis.lowest_reachable_a0r(a))) for a in
            (xr[0] * (xr[1] / xr[0]) ** (i / 40) for i in range(41))]
    edge = [(a, y) for a, y in edge if ax.yr[0] <= y <= ax.yr[1]]
    if len(edge) >= 2:
        ax.polyline(edge, "#b03030", 1.5)
    lo_phi, hi_phi = 0.15, 0.65
    for (r, w, E, a), v in sorted(cells.items()):
        phi = sum(x["phi"] for x in v) / len(v)
        c = colour((phi - lo_phi) / (hi_phi - lo_phi))
        ax.point(a, math.log10(v[0]["a0R"]), RADIUS_MARKER.get(r, "circle"), c,
                 filled=reanalysis.in_envelope(v[0]) and reanalysis.in_jkr(v[0]), size=5)
    body = ax.out + colourbar(700, 60, lo_phi, hi_phi, "φ (seed mean)", [0.2, 0.3, 0.4, 0.5, 0.6], log=False)
    body += shape_legend(110, 500)
    body += ['<text x="270" y="504" font-size="12">filled: inside the gravity envelope and JKR (Tabor ≥ 1); open: outside either</text>',
             '<text x="270" y="520" font-size="12">red: the lowest a0/R inside both (r_p ≤ 50 µm, w ≤ 30 mJ/m², any E)</text>',
             '<text x="270" y="536" font-size="12">dashed: equal U0/v_c = 1.31 / (√Ad · a0/R)</text>']
    with open(path, "w") as f:
        f.write(svg.document(800, 580, body))
    return True


def statistics_median(v):
    v = sorted(v)
    n = len(v)
    return v[n // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2


def relabel(element, yt):
    """A y tick label drawn in log10 units, written back as its value."""
    for v in yt:
        tag = f'>{math.log10(v):g}</text>'
        if element.endswith(tag) and 'text-anchor="end"' in element:
            return element[: -len(tag)] + f'>{v:g}</text>'
    return element


def clip_line(line, ax):
    """A straight segment (log x, y) clipped to the axes, or None."""
    (xa, ya), (xb, yb) = line
    la, lb = math.log10(xa), math.log10(xb)
    lo, hi = ax.yr
    pts = []
    for s in [i / 200 for i in range(201)]:
        lx, y = la + (lb - la) * s, ya + (yb - ya) * s
        if lo <= y <= hi:
            pts.append((10 ** lx, y))
    return (pts[0], pts[-1]) if len(pts) >= 2 else None


def eos_ends_svg(rows, analysis, path):
    """(Z, φ) of the runs the equation of state is fitted to, coloured by a0/R, with each curve form's
    best fit under either end point (MLP (2, 1/8), ballistic (2, 0.15)) and with the end point free."""
    pts = [x for x in rows if 2.0 <= x["z"] <= 6.0 and x.get("a0R")]
    if not pts:
        return False
    ax = svg.Axes(80, 40, 520, 400, (1.9, 4.4), (0.05, 0.65))
    ax.frame("Z", "φ", [2, 2.5, 3, 3.5, 4], [0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    inside_or_raise(ax, [(x["z"], x["phi"]) for x in pts], "the end-point figure")
    ax.out.append(f'<line x1="{ax.X(reanalysis.Z_SINGLE_VALUED):.1f}" y1="{ax.y0}" x2="{ax.X(reanalysis.Z_SINGLE_VALUED):.1f}" '
                  f'y2="{ax.y0 + ax.h}" stroke="#bbbbbb" stroke-dasharray="2 3"/>')
    zs = [2.0 + 0.05 * k for k in range(48)]
    styles = {"eos": ("#1f4e9c", None), "quadratic": ("#d1495b", "6 3"), "cubic": ("#2a9d55", "2 2")}
    full = analysis["subsets"]["all"]
    for form, (c, dash) in styles.items():
        t = full[form]
        for end, width in (("mlp", 1.2), ("ballistic", 2.4)):
            h = t["held"][end]
            ax.polyline([(z, curve_phi(form, h, z)) for z in zs], c, width, dash=dash)
    lo, hi, tt = a0r_scale(pts)
    for x in sorted(pts, key=lambda x: x["a0R"]):
        ax.point(x["z"], x["phi"], RADIUS_MARKER.get(x["r"], "circle"), colour(tt(x["a0R"])), size=3.5)
    ax.point(2.0, reanalysis.PHI_MLP, "down", "black", filled=False, size=6)
    ax.point(2.0, reanalysis.PHI_BALLISTIC, "triangle", "black", filled=False, size=6)
    body = ax.out + colourbar(690, 60, lo, hi, "a0/R", [v for v in (0.01, 0.02, 0.05) if lo <= v <= hi])
    legend = [("#1f4e9c", None, "the project's EOS branch (b(2), c3)"), ("#d1495b", "6 3", "quadratic in Z − 2"),
              ("#2a9d55", "2 2", "cubic in Z − 2")]
    for k, (c, dash, label) in enumerate(legend):
        y = 496 + 16 * k
        d = f' stroke-dasharray="{dash}"' if dash else ""
        body.append(f'<line x1="100" y1="{y}" x2="130" y2="{y}" stroke="{c}" stroke-width="2"{d}/>')
        body.append(f'<text x="136" y="{y + 4}" font-size="12">{label}</text>')
    body += ['<text x="400" y="500" font-size="12">thin: held at MLP (2, 1/8) (open ▽)</text>',
             '<text x="400" y="516" font-size="12">thick: held at ballistic (2, 0.15) (open △)</text>',
             '<text x="400" y="532" font-size="12">every curve fitted to all the runs drawn</text>',
             f'<text x="400" y="548" font-size="12">dotted: Z = {reanalysis.Z_SINGLE_VALUED:g}; above it φ(Z) is not single-valued</text>']
    with open(path, "w") as f:
        f.write(svg.document(780, 570, body))
    return True


def curve_phi(form, fit, z):
    """φ(Z) of one fit: the EOS branch at its (b(2), c3), or φ(2) + Σ a_k (Z − 2)^k."""
    if form == "eos":
        return eos_branch.phi(z, fit["b"], fit["c3"])
    return fit["phi2"] + sum(c * (z - 2.0) ** (k + 1) for k, c in enumerate(fit["slopes"]))
