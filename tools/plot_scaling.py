#!/usr/bin/env python3
"""Draws how the tracker's cost grows (docs/performance.md, "Scaling") as one SVG.

    build/tests/benchmarks/bench_scaling --benchmark_format=json > scaling.json
    build/tests/benchmarks/bench_stages --benchmark_filter='guided:1/threads:1' \
        --benchmark_format=json > stages.json
    tools/plot_scaling.py scaling.json stages.json > docs/images/scaling.svg

Three panels: one energy + gradient evaluation (CPU microseconds) against the number of
image Gaussians and against the number of model Gaussians (bench_scaling), and the default
tracker's median whole frame and its reduction stage (ms) against the input's pixel count
(bench_stages' width argument). Each curve comes with its least-squares straight line
(dashed): a curve that follows it, or bends under it, grows linearly or better.
No dependencies beyond the standard library.
"""
import json
import sys

W, H = 300, 230          # one panel
LEFT, BOTTOM, TOP, RIGHT = 58, 44, 30, 14


def load(path):
    with open(path) as f:
        return json.load(f)["benchmarks"]


def tick(v):
    return f"{v:.0f}" if v >= 20 else f"{v:.2g}"


def line_fit(pts):
    """Least-squares y = a + b x."""
    n = len(pts)
    mx = sum(x for x, _ in pts) / n
    my = sum(y for _, y in pts) / n
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    b = sum((x - mx) * (y - my) for x, y in pts) / sxx if sxx > 0 else 0.0
    return my - b * mx, b


def panel(x0, title, xlabel, ylabel, series):
    """series: list of (label, colour, [(x, y), ...]). Returns SVG elements."""
    xs = [x for _, _, pts in series for x, _ in pts]
    ys = [y for _, _, pts in series for _, y in pts]
    xmax = max(xs) * 1.05
    ymax = max(ys) * 1.15
    pw, ph = W - LEFT - RIGHT, H - TOP - BOTTOM

    def sx(x):
        return x0 + LEFT + pw * x / xmax

    def sy(y):
        return TOP + ph * (1 - y / ymax)

    out = [f'<text x="{x0 + W / 2}" y="16" text-anchor="middle" font-weight="bold">{title}</text>',
           f'<line x1="{sx(0)}" y1="{sy(0)}" x2="{sx(xmax)}" y2="{sy(0)}" stroke="black"/>',
           f'<line x1="{sx(0)}" y1="{sy(0)}" x2="{sx(0)}" y2="{sy(ymax)}" stroke="black"/>',
           f'<text x="{x0 + LEFT + pw / 2}" y="{H - 8}" text-anchor="middle">{xlabel}</text>',
           f'<text transform="translate({x0 + 14},{TOP + ph / 2}) rotate(-90)" '
           f'text-anchor="middle">{ylabel}</text>']
    for k in range(5):
        yv = ymax * k / 4
        xv = xmax * k / 4
        out.append(f'<text x="{sx(0) - 4}" y="{sy(yv) + 4}" text-anchor="end">{tick(yv)}</text>')
        out.append(f'<text x="{sx(xv)}" y="{sy(0) + 14}" text-anchor="middle">{tick(xv)}</text>')
    legend_y = TOP + 4
    for label, colour, pts in series:
        pts = sorted(pts)
        a, b = line_fit(pts)
        x_first, x_last = pts[0][0], pts[-1][0]
        out.append(f'<line x1="{sx(x_first)}" y1="{sy(a + b * x_first)}" x2="{sx(x_last)}" '
                   f'y2="{sy(a + b * x_last)}" stroke="{colour}" stroke-dasharray="4,3" stroke-opacity="0.6"/>')
        path = " ".join(f"{sx(x):.1f},{sy(y):.1f}" for x, y in pts)
        out.append(f'<polyline points="{path}" fill="none" stroke="{colour}" stroke-width="2"/>')
        for x, y in pts:
            out.append(f'<circle cx="{sx(x):.1f}" cy="{sy(y):.1f}" r="3" fill="{colour}"/>')
        out.append(f'<text x="{sx(0) + 8}" y="{legend_y + 10}" fill="{colour}">{label}</text>')
        legend_y += 14
    return out


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot_scaling.py SCALING.json STAGES.json > scaling.svg")
    scaling, stages = load(sys.argv[1]), load(sys.argv[2])

    def cpu_us(b):
        return b["cpu_time"] * {"us": 1.0, "ms": 1e3, "ns": 1e-3}[b["time_unit"]]

    image = [(b["image_gaussians"], cpu_us(b)) for b in scaling if "VsImageGaussians" in b["name"]]
    model = [(b["model_gaussians"], cpu_us(b)) for b in scaling if "VsModelGaussians" in b["name"]]
    frame, reduction = [], []
    for b in stages:
        name = b["name"]
        if "guided:1/threads:1" not in name:
            continue
        width = int(name.split("width:")[1].split("/")[0])
        pixels = width * width * 3 / 4 / 1e3  # 4:3 frames, kilopixels
        frame.append((pixels, b["frame_median_ms"]))
        reduction.append((pixels, b["reduction_ms"]))
    if not (image and model and frame):
        sys.exit("plot_scaling.py: the JSON files lack the expected benchmarks")
    body = []
    body += panel(0, "Energy vs image Gaussians", "image Gaussians", "us per evaluation",
                  [("energy + gradient", "#1f77b4", image)])
    body += panel(W, "Energy vs model Gaussians", "model Gaussians", "us per evaluation",
                  [("energy + gradient", "#d62728", model)])
    body += panel(2 * W, "Frame vs input resolution", "input kilopixels", "ms per frame",
                  [("whole frame (median)", "#2ca02c", frame), ("reduction (mean)", "#9467bd", reduction)])
    print(f'<svg xmlns="http://www.w3.org/2000/svg" width="{3 * W}" height="{H}" '
          f'font-family="sans-serif" font-size="11">')
    print(f'<rect width="{3 * W}" height="{H}" fill="white"/>')
    print("\n".join(body))
    print("</svg>")


if __name__ == "__main__":
    main()
