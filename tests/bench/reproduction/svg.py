"""Small SVG writers for the reproduction's figures: axes with log or linear x, markers, error bars,
lines, bands, an inset, and sphere packings drawn as shaded spheres in an isometric view."""
import math

MARKERS = ("circle", "square", "triangle", "diamond", "down")


def marker(shape, x, y, size, fill, stroke):
    s = size
    if shape == "circle":
        return f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{s:.1f}" fill="{fill}" stroke="{stroke}"/>'
    if shape == "square":
        return f'<rect x="{x-s:.1f}" y="{y-s:.1f}" width="{2*s:.1f}" height="{2*s:.1f}" fill="{fill}" stroke="{stroke}"/>'
    if shape == "triangle":
        return f'<polygon points="{x:.1f},{y-s*1.2:.1f} {x-s*1.1:.1f},{y+s*0.8:.1f} {x+s*1.1:.1f},{y+s*0.8:.1f}" fill="{fill}" stroke="{stroke}"/>'
    if shape == "down":
        return f'<polygon points="{x:.1f},{y+s*1.2:.1f} {x-s*1.1:.1f},{y-s*0.8:.1f} {x+s*1.1:.1f},{y-s*0.8:.1f}" fill="{fill}" stroke="{stroke}"/>'
    return f'<polygon points="{x:.1f},{y-s*1.3:.1f} {x+s:.1f},{y:.1f} {x:.1f},{y+s*1.3:.1f} {x-s:.1f},{y:.1f}" fill="{fill}" stroke="{stroke}"/>'


class Axes:
    """A plot area at (x0, y0) of size w × h in the SVG, data ranges and optional log x."""

    def __init__(self, x0, y0, w, h, xr, yr, xlog=False):
        self.x0, self.y0, self.w, self.h = x0, y0, w, h
        self.xr, self.yr, self.xlog = xr, yr, xlog
        self.out = []

    def X(self, x):
        lo, hi = self.xr
        if self.xlog:
            x, lo, hi = math.log10(x), math.log10(lo), math.log10(hi)
        return self.x0 + (x - lo) / (hi - lo) * self.w

    def Y(self, y):
        lo, hi = self.yr
        return self.y0 + self.h - (y - lo) / (hi - lo) * self.h

    def frame(self, xlabel, ylabel, xticks, yticks, font=12):
        o = self.out
        o.append(f'<rect x="{self.x0}" y="{self.y0}" width="{self.w}" height="{self.h}" fill="white" stroke="black"/>')
        for t in xticks:
            label = (f"10<tspan dy='-5' font-size='{font-3}'>{int(round(math.log10(t)))}</tspan>" if self.xlog else f"{t:g}")
            o.append(f'<line x1="{self.X(t):.1f}" y1="{self.y0+self.h}" x2="{self.X(t):.1f}" y2="{self.y0+self.h-5}" stroke="black"/>')
            o.append(f'<text x="{self.X(t):.1f}" y="{self.y0+self.h+font+4}" text-anchor="middle" font-size="{font}">{label}</text>')
        for t in yticks:
            o.append(f'<line x1="{self.x0}" y1="{self.Y(t):.1f}" x2="{self.x0+5}" y2="{self.Y(t):.1f}" stroke="black"/>')
            o.append(f'<text x="{self.x0-5}" y="{self.Y(t)+4:.1f}" text-anchor="end" font-size="{font}">{t:g}</text>')
        o.append(f'<text x="{self.x0+self.w/2}" y="{self.y0+self.h+2*font+10}" text-anchor="middle" font-size="{font+1}">{xlabel}</text>')
        yc = self.y0 + self.h / 2
        o.append(f'<text x="{self.x0-38}" y="{yc}" transform="rotate(-90 {self.x0-38} {yc})" text-anchor="middle" font-size="{font+1}">{ylabel}</text>')

    def hline(self, y, label, color="gray"):
        self.out.append(f'<line x1="{self.x0}" y1="{self.Y(y):.1f}" x2="{self.x0+self.w}" y2="{self.Y(y):.1f}" stroke="{color}" stroke-dasharray="5 4"/>')
        self.out.append(f'<text x="{self.x0+4}" y="{self.Y(y)-4:.1f}" fill="{color}" font-size="11">{label}</text>')

    def vline(self, x, label, color="gray"):
        self.out.append(f'<line x1="{self.X(x):.1f}" y1="{self.y0}" x2="{self.X(x):.1f}" y2="{self.y0+self.h}" stroke="{color}" stroke-dasharray="5 4"/>')
        self.out.append(f'<text x="{self.X(x)+4:.1f}" y="{self.y0+14}" fill="{color}" font-size="11">{label}</text>')

    def point(self, x, y, shape, color, filled=True, size=4.5, yerr=None):
        if yerr:
            self.out.append(f'<line x1="{self.X(x):.1f}" y1="{self.Y(y-yerr):.1f}" x2="{self.X(x):.1f}" y2="{self.Y(y+yerr):.1f}" stroke="{color}"/>')
        self.out.append(marker(shape, self.X(x), self.Y(y), size, color if filled else "white", color))

    def polyline(self, pts, color, width=1.5, dash=None):
        d = " ".join(f"{self.X(x):.1f},{self.Y(y):.1f}" for x, y in pts)
        extra = f' stroke-dasharray="{dash}"' if dash else ""
        self.out.append(f'<polyline points="{d}" fill="none" stroke="{color}" stroke-width="{width}"{extra}/>')

    def band(self, lower, upper, color, opacity=0.2):
        pts = [(x, y) for x, y in lower] + [(x, y) for x, y in reversed(upper)]
        d = " ".join(f"{self.X(x):.1f},{self.Y(y):.1f}" for x, y in pts)
        self.out.append(f'<polygon points="{d}" fill="{color}" fill-opacity="{opacity}" stroke="none"/>')


def document(width, height, body):
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
            f'viewBox="0 0 {width} {height}" font-family="sans-serif">\n'
            f'<rect width="{width}" height="{height}" fill="white"/>\n' + "\n".join(body) + "\n</svg>\n")


# Contact number colours for the packings (0 … 8+), a sequential palette a reader can tell apart.
Z_COLOURS = ["#3b0f70", "#5c2a9d", "#2166ac", "#1a9850", "#a6d96a", "#fee08b", "#fdae61", "#f46d43", "#d73027"]


def z_colour(z):
    return Z_COLOURS[min(z, len(Z_COLOURS) - 1)]


def packing(positions, contacts, side, x0, y0, scale, title, uid):
    """Spheres in an isometric view (azimuth 45°, elevation 30°), drawn back to front with a radial
    gradient per contact number, the periodic box's footprint outlined. Returns SVG elements."""
    az, el = math.radians(45), math.radians(30)
    ca, sa, ce, se = math.cos(az), math.sin(az), math.cos(el), math.sin(el)

    def project(x, y, z):
        u = (x - side / 2) * ca - (y - side / 2) * sa
        depth = (x - side / 2) * sa + (y - side / 2) * ca
        v = z * ce - depth * se
        return u, v, depth * ce + z * se

    lines = title if isinstance(title, (list, tuple)) else [title]
    out = [f'<text x="{x0}" y="{y0 - 8 - 15 * (len(lines) - 1 - k)}" font-size="13">{t}</text>' for k, t in enumerate(lines)]
    pts = []
    for (x, y, z), c in zip(positions, contacts):
        u, v, d = project(x, y, z)
        pts.append((d, u, v, c))
    if not pts:
        return out
    pts.sort(key=lambda p: p[0], reverse=True)  # far first: larger depth is farther from the viewer
    umin = min(p[1] for p in pts) - 1
    vmax = max(p[2] for p in pts) + 1
    for k, colour in enumerate(Z_COLOURS):
        out.append(f'<defs><radialGradient id="g{uid}_{k}" cx="0.35" cy="0.35" r="0.75">'
                   f'<stop offset="0" stop-color="white" stop-opacity="0.9"/>'
                   f'<stop offset="0.35" stop-color="{colour}"/><stop offset="1" stop-color="black" stop-opacity="0.85"/>'
                   f'</radialGradient></defs>')
    # The floor's footprint (a rhombus in this view).
    corners = [project(0, 0, 0), project(side, 0, 0), project(side, side, 0), project(0, side, 0)]
    poly = " ".join(f"{x0 + (u - umin) * scale:.1f},{y0 + (vmax - v) * scale:.1f}" for u, v, _ in corners)
    out.append(f'<polygon points="{poly}" fill="#eeeeee" stroke="#888888"/>')
    for _, u, v, c in pts:
        k = min(c, len(Z_COLOURS) - 1)
        out.append(f'<circle cx="{x0 + (u - umin) * scale:.1f}" cy="{y0 + (vmax - v) * scale:.1f}" r="{scale:.2f}" '
                   f'fill="url(#g{uid}_{k})" stroke="black" stroke-width="0.15"/>')
    return out


def z_legend(x0, y0):
    out = [f'<text x="{x0}" y="{y0}" font-size="12">contact number</text>']
    for k, colour in enumerate(Z_COLOURS):
        label = f"{k}+" if k == len(Z_COLOURS) - 1 else str(k)
        out.append(f'<circle cx="{x0 + 8 + 26 * k}" cy="{y0 + 14}" r="7" fill="{colour}" stroke="black" stroke-width="0.5"/>')
        out.append(f'<text x="{x0 + 8 + 26 * k}" y="{y0 + 36}" text-anchor="middle" font-size="11">{label}</text>')
    return out
