#!/usr/bin/python3
"""granshock sweep page.

Usage: /usr/bin/python3 plot_sweep.py DIR

Reads DIR/sweep.json (the sweep's table, written by validation/sweep_table.cpp: one row per point, NaN
as null) and writes DIR/index.html: each diagnostic of the table against each varied key, one panel per
(diagnostic, key), MD and continuum as two series, error bars where the table has standard errors. With
more than one varied key, the points that share the other keys' values are joined by a line and told
apart by the legend. The figures are embedded as base64 PNG (the page opens from disk) and also saved as
DIR/figures/*.png. The page is written under a temporary name and renamed into place last.

This script computes nothing that is reported: every number comes from sweep.json.
"""
import base64
import html
import io
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DIAGNOSTICS = [
    ("impact_phase", "impact phase ft"),
    ("front_speed_lab", "front speed, lab frame (sqrt(g sigma))"),
    ("front_speed_plate", "front speed, plate frame (sqrt(g sigma))"),
    ("mach", "Mach number"),
    ("peak_T", "peak T (g sigma)"),
    ("plate_pressure_peak", "plate-pressure peak (m g / sigma^2)"),
    ("collisions_per_grain_per_cycle_gg", "grain-grain collisions per grain per cycle"),
    ("collisions_per_grain_per_cycle_gp", "grain-plate collisions per grain per cycle"),
    ("rot_to_trans_ke", "rotational / translational kinetic energy"),
]
COMPARISONS = [("E_nu", "E_nu, continuum against MD"), ("E_T", "E_T, continuum against MD")]
STYLE = {"md": ("MD", "o", "C0"), "continuum": ("continuum", "s", "C1")}


def esc(s):
    return html.escape(str(s))


def number(v):
    """The value as a float, or None: a varied key's value is text (a number, or a word such as a model)."""
    if v is None:
        return None
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def axis_positions(values):
    """Numeric values are drawn at their value; words at their place in the list, labelled."""
    nums = [number(v) for v in values]
    if all(n is not None for n in nums):
        return nums, None
    return list(range(len(values))), list(values)


def groups_of(rows, key, others):
    """The rows that share every other key's value (and the scene), in the order they first appear."""
    out = {}
    for r in rows:
        tag = tuple([r["scene"]] + [r[o] for o in others])
        out.setdefault(tag, []).append(r)
    return out


def panel(ax, rows, key, values, column, engines):
    xs, words = axis_positions(values)
    pos = dict(zip(values, xs))
    others = [o for o in AXES if o != key]
    groups = groups_of(rows, key, others)
    drew = False
    for gi, (tag, grp) in enumerate(groups.items()):
        suffix = ""
        if len(groups) > 1:
            named = [(o, v) for o, v in zip(["scene"] + others, tag) if o != "scene" or len(SCENES) > 1]
            suffix = ", " + ", ".join(f"{o}={v}" for o, v in named)
        for eng in engines:
            col = f"{eng}.{column}" if eng else column
            pts = sorted(((pos[r[key]], number(r.get(col)), number(r.get(col + "_err"))) for r in grp
                          if number(r.get(col)) is not None), key=lambda p: p[0])
            if not pts:
                continue
            name, marker, colour = STYLE.get(eng, ("", "D", "C2"))
            ls = ["-", "--", ":", "-."][gi % 4]
            ax.errorbar([p[0] for p in pts], [p[1] for p in pts],
                        yerr=[p[2] if p[2] is not None else 0.0 for p in pts],
                        marker=marker, color=colour if len(groups) == 1 else None, linestyle=ls, capsize=3,
                        label=(name + suffix).strip(", ") or None)
            drew = True
    ax.set_xlabel(key)
    if words:
        ax.set_xticks(xs)
        ax.set_xticklabels(words, rotation=20)
    if drew:
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, "no values", ha="center", va="center", transform=ax.transAxes)
    return drew


def figure_html(fig, name, figdir):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    fig.savefig(os.path.join(figdir, name + ".png"), dpi=90, bbox_inches="tight")
    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return f'<figure><img alt="{esc(name)}" src="data:image/png;base64,{data}"></figure>'


def main(outdir):
    global AXES
    with open(os.path.join(outdir, "sweep.json")) as f:
        table = json.load(f)
    rows = table["rows"]
    AXES = [a["key"] for a in table["axes"]]
    engines = table["engines"]
    figdir = os.path.join(outdir, "figures")
    os.makedirs(figdir, exist_ok=True)
    defs = table.get("definitions", {})

    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>granshock sweep</title>",
             "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}"
             "td,th{border:1px solid #ccc;padding:2px 6px;font-size:12px}figure{margin:0}</style></head><body>",
             f"<h1>granshock sweep: {len(rows)} points</h1>",
             "<p>Varied: " + "; ".join(esc(f"{a['key']} = {', '.join(a['values'])}") for a in table["axes"])
             + f". Engines: {esc(', '.join(engines))}. granshock {esc(table.get('granshock_version', ''))}.</p>",
             "<nav><ul>"]
    if table.get("command"):
        words = [w if w and all(ch.isalnum() or ch in "._-+=,:/" for ch in w) else "'" + w.replace("'", "'\\''") + "'"
                 for w in table["command"]]
        parts.insert(4, "<p>Reproduce (the sweep's directory is resumed, so this runs only what is missing):</p>"
                        f"<pre>{esc(' '.join(words))}</pre>")
    SCENES[:] = sorted({r["scene"] for r in rows})

    def has_values(column, engs):
        return any(number(r.get(f"{e}.{column}" if e else column)) is not None for r in rows for e in engs)

    # A quantity none of the engines has (the collision rates of a continuum-only sweep) gets no figure.
    entries = [(c, t, engines) for c, t in DIAGNOSTICS] + [(c, t, [""]) for c, t in COMPARISONS if c in table["columns"]]
    entries = [e for e in entries if has_values(e[0], e[2])]
    for c, t, _ in entries:
        parts.append(f"<li><a href='#{esc(c)}'>{esc(t)}</a></li>")
    parts.append("<li><a href='#table'>the table</a></li></ul></nav>")
    for column, title, engs in entries:
        parts.append(f"<h2 id='{esc(column)}'>{esc(title)}</h2>")
        if column in defs:
            parts.append(f"<p>{esc(defs[column])}</p>")
        fig, axs = plt.subplots(1, len(AXES), figsize=(4.2 * len(AXES), 3.2), squeeze=False)
        for ax, axis in zip(axs[0], table["axes"]):
            panel(ax, rows, axis["key"], axis["values"], column, engs)
            ax.set_ylabel(title, fontsize=8)
        parts.append(figure_html(fig, column, figdir))
    parts.append("<h2 id='table'>The table</h2><p>Also in sweep.csv and sweep.json beside this page's "
                 "directory; each point's profiles and logs are in its label's directory (linked).</p><table><tr>")
    cols = table["columns"]
    parts.extend(f"<th>{esc(c)}</th>" for c in cols)
    parts.append("</tr>")
    for r in rows:
        cells = []
        for c in cols:
            v = r.get(c)
            if c == "label":
                # The point's directory, beside this page's: its profiles and the runs' logs.
                links = " ".join(f"<a href='../{esc(v)}/{e}.h5'>{e}</a> (<a href='../{esc(v)}/{e}.log'>log</a>)"
                                 for e in engines)
                cells.append(f"{esc(v)}<br>{links}")
                continue
            cells.append("" if v is None else (f"{v:.4g}" if isinstance(v, float) else esc(v)))
        parts.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    parts.append("</table>")
    for n in table.get("notes", []):
        parts.append(f"<p>note: {esc(n)}</p>")
    parts.append("</body></html>\n")
    tmp = os.path.join(outdir, ".index.html.tmp")
    with open(tmp, "w") as f:
        f.write("".join(parts))
    os.replace(tmp, os.path.join(outdir, "index.html"))


AXES = []
SCENES = []

if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.stderr.write("usage: plot_sweep.py DIR\n")
        sys.exit(2)
    main(sys.argv[1])
