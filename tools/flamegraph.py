#!/usr/bin/env python3
"""A flame graph (SVG) of where a program's time goes, from `perf script` output.

    perf record -F 1500 --call-graph dwarf,65528 -o perf.data build/tools/gausshand track SEQ --out OUT
    perf script -i perf.data | tools/flamegraph.py --root "Tracker::Impl::Track" --title '...' > flame.svg

Each sample's call stack is folded into a path from the outermost frame to the innermost;
a box's width is the share of samples whose stack passes through it. --root keeps only the
samples under the first frame whose name contains the text and draws from there (e.g. the
tracker's frame step without the program's start-up and file reading). Names are shortened
to namespace-free `Class::function`. Standard library only.
"""
import argparse
import collections
import html
import re
import sys


def short_name(symbol):
    """'gausshand::Energy::Impl::CollectPairs(bool, bool)' -> 'Energy::Impl::CollectPairs'."""
    s = symbol.strip()
    depth, out = 0, []
    for ch in s:  # drop template arguments and parameter lists
        if ch in "<(":
            depth += 1
        elif ch in ">)":
            depth = max(0, depth - 1)
        elif depth == 0:
            out.append(ch)
    s = "".join(out)
    s = re.sub(r"\s*\[clone[^\]]*\]", "", s)
    s = s.split(" ")[-1] if " " in s else s
    for prefix in ("gausshand::", "(anonymous namespace)::", "tracker_internal::", "cli::"):
        s = s.replace(prefix, "")
    return s or symbol


def read_stacks(lines):
    """Yields one list of frames (innermost first) per sample of `perf script` output."""
    stack = []
    for line in lines:
        line = line.rstrip("\n")
        if not line.strip():
            if stack:
                yield stack
            stack = []
            continue
        if line[0] in " \t":
            parts = line.strip().split(" ", 1)
            if len(parts) == 2:
                sym = re.sub(r"\s+\([^)]*\)$", "", parts[1])  # the "(library)" suffix
                sym = re.sub(r"\+0x[0-9a-f]+$", "", sym)  # the offset in the function
                if sym and sym != "[unknown]":
                    stack.append(short_name(sym))
    if stack:
        yield stack


def fold(stacks, root):
    counts = collections.Counter()
    for st in stacks:
        path = list(reversed(st))
        if root:
            idx = next((i for i, f in enumerate(path) if root in f), None)
            if idx is None:
                continue
            path = path[idx:]
        counts[tuple(path)] += 1
    return counts


def colour(name):
    h = sum(ord(c) for c in name)
    return "rgb(%d,%d,%d)" % (205 + h % 50, 80 + (h * 7) % 120, 40 + (h * 13) % 50)


def render(counts, title, width=1200, row=17):
    total = sum(counts.values())
    # Tree of (name -> [count, children]).
    tree = {}
    for path, n in counts.items():
        node = tree
        for f in path:
            entry = node.setdefault(f, [0, {}])
            entry[0] += n
            node = entry[1]
    rows = []

    def walk(node, x, level):
        for name, (n, children) in sorted(node.items(), key=lambda kv: -kv[1][0]):
            w = width * n / total
            if w >= 0.5:
                rows.append((x, level, w, name, n))
                walk(children, x, level + 1)
            x += w

    walk(tree, 0.0, 0)
    levels = 1 + max((r[1] for r in rows), default=0)
    height = (levels + 2) * row + 10
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="monospace" '
           'font-size="11">' % (width, height),
           '<rect width="100%" height="100%" fill="#fdfdf6"/>',
           '<text x="6" y="14" font-size="13">%s (%d samples)</text>' % (html.escape(title), total)]
    for x, level, w, name, n in rows:
        y = 2 * row + level * row  # outermost frame on top (an icicle graph)
        label = "%s %.1f%%" % (name, 100.0 * n / total)
        out.append('<g><title>%s</title><rect x="%.1f" y="%d" width="%.1f" height="%d" fill="%s" '
                   'stroke="#fdfdf6" stroke-width="0.5"/>' % (html.escape(label), x, y, w, row - 1, colour(name)))
        chars = int(w / 6.6)
        if chars >= 4:
            text = label if len(label) <= chars else label[: chars - 2] + ".."
            out.append('<text x="%.1f" y="%d">%s</text>' % (x + 2, y + row - 5, html.escape(text)))
        out.append("</g>")
    out.append("</svg>")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", default="", help="draw from the first frame whose name contains this")
    ap.add_argument("--title", default="where the time goes")
    ap.add_argument("--width", type=int, default=1200)
    args = ap.parse_args()
    counts = fold(read_stacks(sys.stdin), args.root)
    if not counts:
        sys.exit("flamegraph.py: no samples" + (" under '%s'" % args.root if args.root else ""))
    sys.stdout.write(render(counts, args.title, args.width))


if __name__ == "__main__":
    main()
