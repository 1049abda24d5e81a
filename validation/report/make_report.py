#!/usr/bin/python3
"""granshock report page.

Usage: /usr/bin/python3 make_report.py DIR

Reads DIR/metrics.json (written by validation/report.cpp: every number of the report, NaN as null) and
the profile files it names (HDF5, read with h5py), and writes DIR/index.html: one self-contained page
(figures embedded as base64 PNG, no external files, opens from disk). The figures are also saved as
DIR/figures/*.png. The page is written under a temporary name and renamed into place last, so a failed
run never leaves an index.html that looks complete. Any failure ends with a traceback on stderr and a
non-zero exit code, which the C++ caller turns into an exception.

This script computes nothing that is reported as a number: diagnostics and metrics come from
metrics.json. It only draws the profiles (which it reads from the files) and lays out the tables.
"""
import base64
import html
import io
import json
import math
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402

# Where a temperature (T, Theta) or a mean velocity w is drawn. MD: bins with nu < NU_MASK_MD hold too
# few grain samples for the moments to mean much. Continuum: cells with nu < NU_MASK_CONTINUUM are the
# near-vacuum above and below the layer (the solver's density floor is 1e-6), where T and w are numbers
# of the scheme, not of any material. Both are stated in the captions.
# The thresholds come from metrics.json ("plot_masks", set by ReportOptions); these are the defaults.
NU_MASK_MD = 0.01
NU_MASK_CONTINUUM = 1e-3
MASK_NOTE = ""


def set_masks(masks):
    global NU_MASK_MD, NU_MASK_CONTINUUM, MASK_NOTE
    NU_MASK_MD = float(masks.get("md_nu_min", NU_MASK_MD))
    NU_MASK_CONTINUUM = float(masks.get("continuum_nu_min", NU_MASK_CONTINUUM))
    MASK_NOTE = (f"T, Θ and w are drawn only where there is material: MD bins with ν ≥ {NU_MASK_MD:g} (fewer grain "
                 f"samples make the moments meaningless), continuum cells with ν ≥ {NU_MASK_CONTINUUM:g} (below that "
                 "is the near-vacuum above and below the layer).")


def nu_mask(inp):
    return NU_MASK_MD if inp["role"] == "md" else NU_MASK_CONTINUUM

UNITS = {
    "impact_phase": "ft",
    "front_speed_lab": "√(gσ)",
    "front_speed_plate": "√(gσ)",
    "front_w_ahead_plate": "√(gσ)",
    "front_sound_speed_ahead": "√(gσ)",
    "mach": "1",
    "peak_T": "gσ",
    "peak_T_z": "σ",
    "peak_T_phase": "ft",
    "z_cm_mean": "σ",
    "z_cm_max": "σ",
    "z_cm_min": "σ",
    "spread_mean": "σ",
    "spread_max": "σ",
    "spread_min": "σ",
}
NAMES = {
    "impact_phase": "impact phase",
    "front_speed_lab": "front speed, lab frame",
    "front_speed_plate": "front speed, plate frame",
    "front_w_ahead_plate": "velocity of the material ahead (plate frame)",
    "front_sound_speed_ahead": "sound speed ahead of the front",
    "mach": "Mach number",
    "peak_T": "peak temperature (in the layer)",
    "peak_T_z": "height of the peak temperature",
    "peak_T_phase": "phase of the peak temperature",
    "z_cm_mean": "centre of mass, cycle mean",
    "z_cm_max": "centre of mass, highest",
    "z_cm_min": "centre of mass, lowest",
    "spread_mean": "layer spread, cycle mean",
    "spread_max": "layer spread, largest",
    "spread_min": "layer spread, smallest",
}


def arr(x):
    """JSON list (null = NaN) to a float array."""
    return np.array([np.nan if v is None else v for v in (x or [])], dtype=float)


def load_profile(path):
    out = {}
    with h5py.File(path, "r") as f:
        for name in ("phase", "z", "nu", "T", "w", "nu_err", "T_err", "w_err", "Theta", "Theta_err", "phase_fine",
                     "plate_pressure", "plate_pressure_err", "z_cm", "z_cm_err", "nu_vol", "nu_vol_err"):
            if name in f and f[name].size > 0:
                out[name] = np.asarray(f[name][...], dtype=float)
    for need in ("phase", "z", "nu", "T"):
        if need not in out:
            raise RuntimeError(f"{path}: the profile file has no /{need}")
    # Volume fractions are drawn like with like: an MD file's sphere-volume fraction (the quantity the
    # metrics compare with the continuum's nu); its centre count stays for the masks of T, Theta and w.
    out["nu_centres"] = out["nu"]
    if "nu_vol" in out:
        out["nu"] = out["nu_vol"]
        if "nu_vol_err" in out:
            out["nu_err"] = out["nu_vol_err"]
    return out


# The MD's per-cycle series (docs/manual.md, the profile file's /series): drawn in this order, with the
# unit each is stored in; a series of a newer file that is not listed here is drawn after these.
SERIES_UNITS = [
    ("collisions_gg", "grain–grain collisions per cycle"),
    ("collisions_gp", "grain–plate collisions per cycle"),
    ("collisions_gw", "grain–sidewall collisions per cycle"),
    ("plate_impulse", "plate impulse per grain, m√(gσ)"),
    ("z_cm", "z_cm at phase 0, σ"),
    ("kinetic_energy", "kinetic energy per grain at phase 0, mgσ"),
    ("rotational_energy", "rotational energy per grain at phase 0, mgσ"),
    ("slab_fraction_max", "densest 1σ slab's volume fraction at phase 0"),
]


def load_series(path):
    """The file's /series as (first_averaged_cycle, cycles, {name: [replica, cycle]}), or None without one."""
    with h5py.File(path, "r") as f:
        if "series" not in f:
            return None
        g = f["series"]
        first = int(g.attrs["first_averaged_cycle"])
        cycle = np.asarray(g["cycle"][...], dtype=float)
        data = {name: np.asarray(g[name][...], dtype=float) for name in g if name != "cycle"}
    known = [n for n, _ in SERIES_UNITS]
    order = [n for n in known if n in data] + sorted(n for n in data if n not in known)
    return first, cycle, {n: data[n] for n in order}


def stationarity(inp):
    """(stationary 1/0, its evidence) from an MD input's /stats; (None, None) for a file without the verdict."""
    return inp.get("stats", {}).get("stationary"), inp.get("stats_text", {}).get("stationarity_evidence")


def draw_series(page, inp, series, name):
    first, cycle, data = series
    units = dict(SERIES_UNITS)
    n = len(data)
    ncol = 2 if n > 1 else 1
    nrow = (n + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(11, 2.3 * nrow + 0.6), squeeze=False, sharex=True)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    replicas = 0
    for ax, (key, v) in zip(axes.flat, data.items()):
        replicas = v.shape[0]
        if first > 0:  # the transient: run, not averaged
            ax.axvspan(cycle[0] - 0.5, first - 0.5, color="#bbbbbb", alpha=0.35, lw=0)
        ax.axvline(first - 0.5, color="k", lw=0.8, ls="--")
        for r in range(v.shape[0]):
            ax.plot(cycle, v[r], lw=0.9, marker="." if v.shape[1] <= 40 else None, ms=3)
        ax.set_title(f"{key}: {units[key]}" if key in units else key, fontsize=9)
        ax.tick_params(labelsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("cycle")
    fig.tight_layout()
    averaged = int(len(cycle) - first)
    page.figure(fig, name, f"{inp['label']}: the per-cycle series of the run, each of its {replicas} "
                f"replica{'s' if replicas != 1 else ''} a line. Shaded: the {first} transient cycle"
                f"{'s' if first != 1 else ''} (run, not averaged); right of the dashed line: the {averaged} averaged "
                "cycles the profiles and errors come from. Values at phase 0 are taken at the start of each cycle.")


def fmt_pm(v, e=None, digits=5):
    """value ± error, the error to two significant digits and the value to the same decimal place."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    if e is None or not math.isfinite(e) or e <= 0:
        return f"{v:.{digits}g}"
    exp = math.floor(math.log10(e)) - 1
    dec = -exp
    if dec < 0 or dec > 8:
        return f"{v:.{digits}g} ± {e:.2g}"
    return f"{v:.{dec}f} ± {e:.{dec}f}"


def fmt_num(v, digits=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if v != 0 and (abs(v) >= 1e6 or abs(v) < 1e-3):
        return f"{v:.{digits - 1}e}"
    return f"{v:.{digits}g}"


def esc(s):
    return html.escape(str(s))


class Page:
    def __init__(self, outdir):
        self.outdir = outdir
        self.parts = []
        self.toc = []  # (level, text, anchor) of the headings with an anchor, for the contents
        self.figdir = os.path.join(outdir, "figures")
        os.makedirs(self.figdir, exist_ok=True)

    def h(self, level, text, anchor=None):
        a = f' id="{esc(anchor)}"' if anchor else ""
        if anchor and level <= 3:
            self.toc.append((level, text, anchor))
        self.parts.append(f"<h{level}{a}>{esc(text)}</h{level}>")

    def p(self, text, cls=None):
        c = f' class="{cls}"' if cls else ""
        self.parts.append(f"<p{c}>{esc(text)}</p>")

    def raw(self, s):
        self.parts.append(s)

    def figure(self, fig, name, caption):
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=100)
        fig.savefig(os.path.join(self.figdir, name + ".png"), dpi=100)
        plt.close(fig)
        data = base64.b64encode(buf.getvalue()).decode("ascii")
        self.parts.append(f'<figure><img alt="{esc(name)}" src="data:image/png;base64,{data}">'
                          f"<figcaption>{esc(caption)}</figcaption></figure>")

    def table(self, header, rows, cls="num"):
        self.parts.append(table_html(header, rows, cls))


def table_html(header, rows, cls="num"):
    out = [f'<table class="{cls}"><thead><tr>']
    out += [f"<th>{esc(h)}</th>" for h in header]
    out.append("</tr></thead><tbody>")
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in r) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1250px; color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; vertical-align: top; }
th { background: #f0f0f0; }
table.num td { text-align: right; } table.num td:first-child { text-align: left; }
figure { margin: 1em 0; } figure img { max-width: 100%; }
figcaption { font-size: 0.9em; color: #444; max-width: 1100px; }
.warn { background: #fff3cd; border: 1px solid #e0c060; padding: 0.5em 1em; }
.note { color: #555; font-size: 0.9em; }
details { margin: 0.5em 0 1em; } summary { cursor: pointer; font-weight: 600; }
code { background: #f4f4f4; padding: 0 3px; }
#verdict { border: 2px solid #888; border-radius: 6px; padding: 0 1em 0.4em; margin: 0.8em 0 1em; }
#verdict h2 { margin-top: 0.4em; } #verdict h3 { font-size: 1em; margin: 0.8em 0 0.2em; }
#verdict table { margin: 0.3em 0 0.6em; } #verdict .warn { font-size: 0.85em; padding: 0.2em 0.8em; }
#verdict .warn ul { margin: 0.2em 0; }
ul.headline { margin: 0.3em 0; padding-left: 1.2em; }
.pass { color: #176317; font-weight: 700; white-space: nowrap; }
.fail { color: #b00020; font-weight: 700; white-space: nowrap; }
.tgt { white-space: nowrap; }
.nodata { color: #777; font-style: italic; white-space: nowrap; }
dl.defs { font-size: 0.82em; color: #444; margin: 0.4em 0; display: grid; grid-template-columns: max-content 1fr;
          gap: 0 0.8em; } dl.defs dt { font-weight: 600; } dl.defs dd { margin: 0; }
#toc { font-size: 0.9em; margin: 0.5em 0 1em; } #toc ul { margin: 0.2em 0; padding-left: 1.2em; columns: 3; }
#toc li.l3 { margin-left: 1.2em; font-size: 0.95em; }
"""


def log_axis_if_wide(ax):
    """Log scale when the data span more than a decade, with plain-number tick labels."""
    ys = []
    for line in ax.get_lines():
        y = np.asarray(line.get_ydata(), dtype=float)
        ys.append(y[np.isfinite(y) & (y > 0)])
    ys = np.concatenate(ys) if ys else np.array([])
    if ys.size and ys.max() > 10 * ys.min():
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(NullFormatter())


def nearest_index(grid, x):
    d = np.abs(((grid - x + 0.5) % 1.0) - 0.5)
    return int(np.argmin(d))


def mass_height(nu, z, fraction):
    m = np.nan_to_num(np.clip(nu, 0, None))
    c = np.cumsum(m)
    if c[-1] <= 0:
        return np.nan
    return float(z[min(np.searchsorted(c, fraction * c[-1]), len(z) - 1)])


def plate_z(inp, phase):
    return inp["amplitude"] * (1.0 - np.cos(2.0 * np.pi * np.asarray(phase)))


def draw_benchmark(page, bench, colours, by_label=None):
    """Log-log wall time against E_nu (left) and E_T (right), one curve per series (engine and friction
    group): measured runs as labelled markers, the MD's 1/sqrt(cycles) law as a dashed line through its
    run, the continuum's grids joined by a line. Entries without a series (older callers) are single points."""
    series = []
    for b in bench:
        key = b.get("series") or b.get("label", "")
        if key not in series:
            series.append(key)
    fig, axes = plt.subplots(1, 2, figsize=(13.0, 4.8))
    any_point = False
    by_label = by_label or {}
    spare = [c for c in colours if c not in by_label.values()] or colours
    for si, key in enumerate(series):
        col = by_label.get(key) or spare[si % len(spare)]
        members = [b for b in bench if (b.get("series") or b.get("label", "")) == key]
        engine = members[0].get("engine", "")
        for ax, field in zip(axes, ("E_nu", "E_T")):
            runs = [b for b in members if b.get("kind", "run") == "run" and b.get("wall_seconds") and b.get(field)]
            law = [b for b in members if b.get("kind") == "law" and b.get("wall_seconds") and b.get(field)]
            if law:
                law.sort(key=lambda b: b["wall_seconds"])
                ax.loglog([b["wall_seconds"] for b in law], [b[field] for b in law], "--", color=col, lw=1.1)
            if runs:
                runs.sort(key=lambda b: b["wall_seconds"])
                mk = "o" if engine == "md" else "s"
                ls = "-" if engine == "continuum" and len(runs) > 1 else ""
                ax.loglog([b["wall_seconds"] for b in runs], [b[field] for b in runs], mk + ls, color=col, ms=6,
                          lw=1.2, label=key)
                for b in runs:
                    ax.annotate(b.get("label", ""), (b["wall_seconds"], b[field]), fontsize=7, xytext=(4, 3),
                                textcoords="offset points", color=col)
                any_point = True
    for ax, field in zip(axes, ("E_nu", "E_T")):
        ax.set_xlabel("wall time of the run (s)")
        ax.set_ylabel(f"{field} (cycle mean, relative)")
        ax.set_title("Density error E_ν" if field == "E_nu" else "Temperature error E_T", fontsize=10)
        ax.grid(alpha=0.3, which="both")
    if any_point:
        handles, labels = axes[0].get_legend_handles_labels()
        fig.tight_layout(rect=(0, 0.05 + 0.035 * ((len(labels) + 1) // 2), 1, 1))
        fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8, frameon=False)
    else:
        fig.tight_layout()
    page.figure(fig, "benchmark", "Run cost against error, log-log, one colour per engine and friction group. MD "
                "(circles): its statistical error from its own error bars, E = √(2/π) Σ err / Σ value, the expected "
                "error against the infinite-cycle mean, at the run's wall time; dashed: the 1/√cycles law through "
                "it (wall time ∝ transient + averaged cycles). Error bars from blocks of cycles miss fluctuations slower "
                "than a block: `granshock bench md-error` measures the exponent and compares the error bars with "
                "independent runs (on the frictional scene, with blocks of 1-4 cycles, they fall short 1.4-2.7×). "
                "Continuum (squares): coarser grids against the finest (the report's own run), a self-convergence "
                "error, so a lower bound of the discretisation error of the coarser grids; the finest grid has no "
                "point of its own. Wall times measured with both cores busy.")
    keys = ["series", "label", "kind", "cycles", "cells", "wall_seconds", "E_nu", "E_T"]
    rows = []
    for b in bench:
        if b.get("kind") == "law":
            continue
        rows.append([fmt_num(b.get(k)) if not isinstance(b.get(k), str) else b.get(k) for k in keys])
    page.table(keys, rows)
    if any(b.get("kind") == "law" for b in bench):
        page.p("The law's points are in metrics.json (benchmark entries of kind \"law\").", "note")


# ---- the verdict: the page's answer first (docs/physics.md §6, the README's fidelity targets)
# Fidelity targets by scene: medians over phases of E_nu and E_T (relative), the plate-pressure peak
# against the MD's, and the impact phase.
TARGETS = {True: {"E_nu": 0.07, "E_T": 0.12}, False: {"E_nu": 0.12, "E_T": 0.25}}
PRESSURE_TOL = 0.25
IMPACT_TOL = 0.02


def finite(v):
    return v is not None and not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)


def median_finite(xs):
    a = arr(xs)
    a = a[np.isfinite(a)]
    return float(np.median(a)) if a.size else None, int(a.size)


def pct(v, digits=1):
    return "—" if not finite(v) else f"{100.0 * v:.{digits}f} %"


def mark(ok):
    """Pass/fail as text (and colour); None: not judged (no number)."""
    if ok is None:
        return '<span class="nodata">no data</span>'
    return '<span class="pass">✓ pass</span>' if ok else '<span class="fail">✗ FAIL</span>'


def diag_entry(c, name):
    for d in c.get("diagnostics", []):
        if d.get("name") == name:
            return d
    return None


def md_floor(M, md_input):
    """The MD's own statistical error (E_nu, E_T) from the benchmark entry of its run, if metrics.json has one."""
    for b in M.get("benchmark") or []:
        if (isinstance(b, dict) and b.get("engine") == "md" and b.get("kind", "run") == "run"
                and md_input["label"] in (b.get("series"), b.get("label"))):
            return b.get("E_nu"), b.get("E_T")
    return None


def raw_table(header, rows, cls="verdict"):
    """Table of cells that are already HTML."""
    out = [f'<table class="{cls}"><thead><tr>'] + [f"<th>{h}</th>" for h in header] + ["</tr></thead><tbody>"]
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def verdict_html(M):
    inputs, comps = M["inputs"], M["comparisons"]
    out = ['<section id="verdict"><h2>Verdict</h2>']

    # -- MD against each continuum model, per friction group
    mvc = [c for c in comps if c["kind"] == "md_vs_continuum"]
    floors = {c["b"]: md_floor(M, inputs[c["b"]]) for c in mvc}
    show_floor = any(f is not None for f in floors.values())
    rows, lines = [], []
    for g in M["groups"]:
        cs = [c for c in mvc if c.get("group") == g]
        if not cs:
            continue
        for c in cs:
            md, co = inputs[c["b"]], inputs[c["a"]]
            tgt = TARGETS[bool(md.get("frictionless", g == "frictionless"))]
            en, nen = median_finite(c["per_phase"]["E_nu"])
            et, net = median_finite(c["per_phase"]["E_T"])
            ok_n = None if en is None else en <= tgt["E_nu"]
            ok_t = None if et is None else et <= tgt["E_T"]
            pa = co["diagnostics"]["impact"]["pressure_max"]
            pb = md["diagnostics"]["impact"]["pressure_max"]
            ratio = pa / pb if finite(pa) and finite(pb) and pb > 0 else None
            ok_p = None if ratio is None else abs(ratio - 1.0) <= PRESSURE_TOL
            d = diag_entry(c, "impact_phase")
            dph = d["diff"] if d and finite(d.get("diff")) else None
            ok_i = None if dph is None else abs(dph) <= IMPACT_TOL
            model = esc(co["label"])
            extra = "; ".join(f"{k} {co['stats_text'][k]}" for k in ("closure",) if co.get("stats_text", {}).get(k))
            if extra:
                model += f'<br><span class="note">{esc(extra)}</span>'
            cell_p = "—" if ratio is None else (f"{fmt_num(pa, 3)} vs MD {fmt_num(pb, 3)} mg/σ²: "
                                                f"{100 * (ratio - 1):+.0f} % <span class=\"tgt\">(±{100 * PRESSURE_TOL:.0f} %)</span>")
            cell_i = "—" if dph is None else (f"Δ = {esc(fmt_pm(dph, d.get('err'), 3))} ft <span class=\"tgt\">(|Δ| ≤ {IMPACT_TOL:g})</span>")
            row = [f"<b>{esc(g)}</b><br><span class=\"note\">{esc(md['scene_name'])}</span>", model,
                   f"{pct(en)} (≤ {100 * tgt['E_nu']:.0f} %) {mark(ok_n)}",
                   f"{pct(et)} (≤ {100 * tgt['E_T']:.0f} %) {mark(ok_t)}",
                   f"{cell_p} {mark(ok_p)}", f"{cell_i} {mark(ok_i)}"]
            if show_floor:
                f = floors.get(c["b"])
                row.append("—" if f is None else f"E_ν {pct(f[0])}, E_T {pct(f[1])}")
            rows.append(row)
            checks = [("E_ν", ok_n), ("E_T", ok_t), ("plate-pressure peak", ok_p), ("impact phase", ok_i)]
            failed = [n for n, ok in checks if ok is False]
            missing = [n for n, ok in checks if ok is None]
            judged = len(checks) - len(missing)
            if not failed and not missing:
                says = '<span class="pass">✓ reproduces the MD</span>: all 4 targets met'
            elif not failed:
                says = (f'<span class="pass">✓ no target missed</span> of the {judged} judged '
                        f"(no data: {esc(', '.join(missing))})")
            else:
                says = (f'<span class="fail">✗ does not reproduce the MD</span>: {len(failed)} of {judged} targets '
                        f"missed ({esc(', '.join(failed))})")
                if missing:
                    says += f"; no data: {esc(', '.join(missing))}"
            lines.append(f"<li><b>{esc(g)}</b>, {esc(co['label'])}: {says}.</li>")
    if rows:
        out.append('<ul class="headline">' + "".join(lines) + "</ul>")
        header = ["friction group / scene", "continuum model (A) against the MD (B)", "E_ν, median over phases",
                  "E_T, median over phases", "plate-pressure peak, A vs MD", "impact phase, A − MD"]
        if show_floor:
            header.append("MD statistical floor")
        out.append(raw_table(header, rows))
    else:
        out.append('<p class="note">No MD/continuum pair within a friction group: nothing to judge.</p>')

    # -- what friction changes: frictional against frictionless, per engine
    fr = [c for c in comps if c["kind"] == "friction"]
    if fr:
        frows = []
        for c in fr:
            a, b = inputs[c["a"]], inputs[c["b"]]
            d = diag_entry(c, "impact_phase")
            shift = fmt_pm(d["diff"], d.get("err"), 3) + " ft" if d and finite(d.get("diff")) else "—"
            coll = []
            for key, what in (("collisions_per_grain_per_cycle_gg", "grain–grain"),
                              ("collisions_per_grain_per_cycle_gp", "grain–plate")):
                xa, xb = a.get("stats", {}).get(key), b.get("stats", {}).get(key)
                if finite(xa) and finite(xb) and xb > 0:
                    coll.append(f"{what} {xa / xb:.3g} ({fmt_num(xa, 3)} / {fmt_num(xb, 3)})")
            pa = a["diagnostics"]["impact"]["pressure_max"]
            pb = b["diagnostics"]["impact"]["pressure_max"]
            pr = f"{pa / pb:.3g} ({fmt_num(pa, 3)} / {fmt_num(pb, 3)} mg/σ²)" if finite(pa) and finite(pb) and pb > 0 else "—"
            en, _ = median_finite(c["per_phase"]["E_nu"])
            et, _ = median_finite(c["per_phase"]["E_T"])
            frows.append([esc(c.get("group", "")), f"{esc(a['label'])} against {esc(b['label'])}", esc(shift),
                          esc("; ".join(coll)) if coll else "—", esc(pr), f"E_ν {pct(en)}, E_T {pct(et)}"])
        out.append("<h3>What friction changes (frictional A against frictionless B, same engine)</h3>")
        out.append(raw_table(["engine", "pair", "impact phase shift A − B", "collision-rate ratio A / B",
                              "plate-pressure peak ratio A / B", "profile change (medians)"], frows))

    # -- warnings
    warns, notes = [], {}
    for inp in inputs:  # one line per distinct note, with every input that has it
        note = inp.get("stats_text", {}).get("md_error_note")
        if note:
            notes.setdefault(note, []).append(inp["label"])
    for note, labels in notes.items():
        warns.append(f"<b>{esc(' and '.join(labels))}</b>: MD error bars may be too small: {esc(note)}")
    for inp in inputs:  # stationarity (MD files from the series on; older files and the continuum have none)
        st, ev = stationarity(inp)
        if st is not None and st != 1:
            warns.append(f"<b>{esc(inp['label'])}</b>: not shown to be stationary, its averages may hold a transient "
                         f"or a drift: {esc(ev or 'no evidence recorded')}")
    warns += [f"comparison skipped: {esc(w)}" for w in M.get("warnings") or []]
    if warns:
        out.append('<div class="warn"><b>Warnings</b><ul>' + "".join(f"<li>{w}</li>" for w in warns) + "</ul></div>")

    # -- what the numbers mean
    defs = [
        ("E_ν", "∫|ν_A − ν_B| dz / ∫ν_B dz per phase, B the MD, with the MD's sphere-volume fraction ν_vol (not its "
                "centre count); shown as the median over phases (phases without a value ignored)."),
        ("E_T", "∫ν_B |T_A − T_B| dz / ∫ν_B T_B dz per phase over the layer (MD bins with ν ≥ 0.01); median over phases."),
        ("plate-pressure peak", "the cycle maximum of the force per area on the plate; the target: within "
                                f"{100 * PRESSURE_TOL:.0f} % of the MD's."),
        ("impact phase", "where the plate pressure first rises past a fraction of its maximum after the flight; "
                         f"target |A − MD| ≤ {IMPACT_TOL:g} of a cycle (shown ± the standard error of the difference)."),
        ("targets", "frictionless scenes E_ν ≤ 7 %, E_T ≤ 12 %; frictional scenes E_ν ≤ 12 %, E_T ≤ 25 % "
                    "(the project's fidelity targets)."),
        ("collision-rate ratio", "collisions per grain per cycle of the frictional run over the frictionless one "
                                 "(MD only; no error available)."),
    ]
    if show_floor:
        defs.append(("MD statistical floor", "the MD's own expected E_ν and E_T against its infinite-cycle mean, from "
                                             "its error bars (Run time against error): a continuum cannot be judged "
                                             "closer than this."))
    out.append('<dl class="defs">' + "".join(f"<dt>{esc(k)}</dt><dd>{esc(v)}</dd>" for k, v in defs) + "</dl>")
    out.append("</section>")
    return "".join(out)


def toc_html(entries):
    items = []
    for level, text, anchor in entries:
        items.append(f'<li class="l{level}"><a href="#{esc(anchor)}">{esc(text)}</a></li>')
    return '<nav id="toc"><b>Contents</b><ul>' + "".join(items) + "</ul></nav>"


def main(outdir):
    with open(os.path.join(outdir, "metrics.json"), encoding="utf-8") as f:
        M = json.load(f)
    set_masks(M.get("plot_masks") or {})
    inputs = M["inputs"]
    groups = M["groups"]
    comps = M["comparisons"]
    profs = [load_profile(inp["path"]) for inp in inputs]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, inp in enumerate(inputs):
        inp["_colour"] = colours[i % len(colours)]
    phases = [x for x in arr(M.get("profile_phases")) if math.isfinite(x)]

    # Heights worth showing: up to where 99.5% of the material lies at any phase, plus a margin.
    ztop = 0.0
    for pr in profs:
        for k in range(pr["nu"].shape[0]):
            h = mass_height(pr["nu"][k], pr["z"], 0.995)
            if math.isfinite(h):
                ztop = max(ztop, h)
    ztop = ztop + 4.0 if ztop > 0 else float(max(pr["z"][-1] for pr in profs))

    page = Page(outdir)
    page.raw(f"<h1>{esc(M.get('title', 'granshock report'))}</h1>")
    # The answer first: the verdict (which also lists the warnings), then the contents.
    page.raw(verdict_html(M))
    toc_at = len(page.parts)
    page.raw("")  # the contents, filled in once every heading is known
    page.p(f"granshock {M.get('granshock_version', '?')}; {len(inputs)} profile files, {len(comps)} comparisons. "
           "Reduced units: grain diameter σ, grain mass m, gravity g; time √(σ/g). Phase ft ∈ [0, 1), "
           "ft = 0 with the plate at its lowest point; heights z of grain centres above the plate's lowest "
           "position. MD values carry one standard error.", "note")

    # ---- inputs
    page.h(2, "Inputs", "inputs")
    page.table(["label", "role", "friction group", "scene", "Γ", "f*", "N", "phases × bins", "file"],
               [[i["label"], i["role"], i["friction_group"], i["scene_name"], fmt_num(i["gamma"]), fmt_num(i["fstar"]),
                 i["grains"], f"{i['phases']} × {i['bins']} (Δz = {fmt_num(i['bin_width'])} σ)", i["path"]]
                for i in inputs], cls="")

    # ---- how the MD error bars were obtained (md/blocking.hpp): a reader must know what one sigma means
    mds = [i for i in inputs if i["role"] == "md"]
    if mds:
        page.h(2, "MD error bars", "md-errors")
        page.p("Each MD value's error is the jackknife over blocks of cycles, scaled by the blocking analysis: the "
               "ratio of the errors from ever longer merged blocks to those of single blocks (pooled over the field), "
               "and with replicas the ratio from their spread, which alone sees a state a run keeps for longer than "
               "itself (used from 4 replicas on).", "note")
        rows = []
        for i in mds:
            st, tx = i.get("stats", {}), i.get("stats_text", {})
            rows.append([i["label"], fmt_num(st.get("replicas", 1)), fmt_num(st.get("blocks", float("nan"))),
                         tx.get("md_error_blocking_nu", ""), fmt_num(st.get("md_error_scale_nu", float("nan"))),
                         fmt_num(st.get("md_error_scale_T", float("nan"))), tx.get("md_error_note", "")])
        page.table(["MD run", "replicas", "blocks", "ν: ratio per level", "ν scale", "T scale", "note"], rows, cls="")

        # ---- the per-cycle series: is what was averaged stationary? (docs/md-method.md, "Stationarity")
        page.h(2, "Series", "series")
        page.p("Each MD run's per-cycle series, transient cycles included; the verdict on stationarity under each "
               "figure (the MSER transient test and the trend test on the averaged cycles).", "note")
        for k, i in enumerate(mds):
            page.h(3, i["label"], f"series-{k}")
            ser = load_series(i["path"])
            if ser is None:
                page.p("No series in this file (written before profiles carried them).", "note")
                continue
            draw_series(page, i, ser, f"series_{k}")
            st, ev = stationarity(i)
            if st is not None:
                page.p(f"{'stationary' if st == 1 else 'not shown to be stationary'}: {ev or 'no evidence recorded'}",
                       None if st == 1 else "warn")

    # ---- profiles at selected phases
    def members(g):
        return [j for j, inp in enumerate(inputs) if inp["friction_group"] == g]

    def draw(ax, j, k, field):
        inp, pr = inputs[j], profs[j]
        z = pr["z"]
        y = pr[field][k].copy()
        e = pr.get(field + "_err")
        e = e[k].copy() if e is not None else None
        if field != "nu":
            keep = np.nan_to_num(pr["nu_centres"][k]) >= nu_mask(inp)
            y[~keep] = np.nan
            if e is not None:
                e[~keep] = np.nan
        c = inp["_colour"]
        if inp["role"] == "md":
            ax.errorbar(z, y, yerr=e, fmt="o", ms=2.5, lw=0.8, elinewidth=0.7, capsize=0, color=c,
                        label=inp["label"])
        else:
            ax.plot(z, y, "-", lw=1.6, color=c, label=inp["label"])
        fr = inp["diagnostics"]["front"]
        fph = arr(fr["phase"])
        hit = np.where(np.abs(((fph - pr["phase"][k] + 0.5) % 1.0) - 0.5) < 1e-9)[0]
        if hit.size:
            ax.axvline(arr(fr["height"])[hit[0]], color=c, ls="--", lw=0.9)

    FIELDS = (("nu", "volume fraction ν", "profiles_nu", "Volume fraction", "Density profiles"),
              ("T", "temperature T (gσ)", "profiles_T", "Granular temperature", "Temperature profiles"),
              ("Theta", "rotational temp. Θ (gσ)", "profiles_Theta", "Rotational temperature",
               "Rotational temperature profiles"),
              ("w", "mean velocity w (√(gσ))", "profiles_w", "Mean vertical velocity", "Velocity profiles"))
    for field, ylabel, fname, what, heading in FIELDS:
        if not phases:
            break
        # Only the groups with an input holding the field (Θ exists only where grains rotate).
        fgroups = [g for g in groups if any(field in profs[j] for j in members(g))]
        if not fgroups:
            continue
        nr, nc = len(phases), len(fgroups)
        fig, axes = plt.subplots(nr, nc, figsize=(6.0 * nc, 2.3 * nr + 0.6), squeeze=False, sharex=True)
        for r, ph in enumerate(phases):
            for cidx, g in enumerate(fgroups):
                ax = axes[r][cidx]
                shown = []
                for j in members(g):
                    if field not in profs[j]:
                        continue
                    k = nearest_index(profs[j]["phase"], ph)
                    shown.append(profs[j]["phase"][k])
                    draw(ax, j, k, field)
                ax.set_xlim(0, ztop)
                if field in ("T", "Theta"):
                    log_axis_if_wide(ax)
                if field == "w":
                    ax.axhline(0.0, color="0.6", lw=0.8)
                label = ", ".join(sorted({f"{x:.3f}" for x in shown}))
                ax.set_title(f"{g}: ft = {label}", fontsize=10)
                if cidx == 0:
                    ax.set_ylabel(ylabel)
                if r == nr - 1:
                    ax.set_xlabel("height z (σ)")
                if r == 0:
                    ax.legend(fontsize=8, loc="upper right")
                ax.grid(alpha=0.3)
        fig.suptitle(f"{what} against height at selected phases", fontsize=12)
        fig.tight_layout()
        cap = ("Rows: phases around the impact of the reference input; columns: friction groups. MD: points "
               "with one-standard-error bars; continuum: lines. Dashed vertical lines: the shock front found "
               "at that phase.")
        if field == "Theta":
            cap += (" Θ = (I/3)⟨|ω|²⟩ per unit mass, only for the inputs that carry rotation (MD with friction, the "
                    "continuum's two-temperature model); the frictionless group has none.")
        if field == "w":
            cap += " w is the lab-frame mean vertical velocity of the grains (positive upward)."
        if field == "nu":
            cap += (" MD ν is the sphere-volume fraction: each sphere sliced exactly over the bins it spans, the "
                    "quantity the continuum's ν is compared with (the centre count, /nu in the MD file, resolves a "
                    "dense bed's layering and can exceed close packing).")
        if field != "nu":
            cap += " " + MASK_NOTE
        page.h(2, heading, fname)
        page.figure(fig, fname, cap)

    # ---- space-time maps
    page.h(2, "Space-time maps", "maps")
    n = len(inputs)
    fig, axes = plt.subplots(n, 2, figsize=(12.5, 3.2 * n + 0.6), squeeze=False)
    for j, (inp, pr) in enumerate(zip(inputs, profs)):
        ph, z = pr["phase"], pr["z"]
        dph = 1.0 / len(ph) if len(ph) > 1 else 1.0
        pe = np.concatenate([ph - 0.5 * dph, [ph[-1] + 0.5 * dph]])
        dz = z[1] - z[0] if len(z) > 1 else 1.0
        ze = np.concatenate([z - 0.5 * dz, [z[-1] + 0.5 * dz]])
        nu = np.ma.masked_invalid(pr["nu"])
        T = np.where(np.nan_to_num(pr["nu_centres"]) >= nu_mask(inp), pr["T"], np.nan)
        T = np.ma.masked_where(~np.isfinite(T) | (T <= 0), T)
        fr = inp["diagnostics"]["front"]
        imp = inp["diagnostics"]["impact"]["phase"]["value"]
        for c, (data, title, cb, kw) in enumerate((
                (nu, "volume fraction ν", "ν", dict(cmap="viridis", vmin=0.0, vmax=max(0.05, float(np.nanmax(pr["nu"]))))),
                (T, "temperature T (gσ)", "T (gσ)", dict(cmap="inferno",
                                                        norm=LogNorm(vmin=max(float(T.min()), 1e-3 * float(T.max())),
                                                                     vmax=float(T.max())) if T.count() else None)))):
            ax = axes[j][c]
            m = ax.pcolormesh(pe, ze, data.T, shading="flat", **kw)
            fig.colorbar(m, ax=ax, label=cb, pad=0.01)
            fine = np.linspace(pe[0], pe[-1], 400)
            ax.plot(fine, plate_z(inp, fine), color="w", lw=1.2, label="plate surface")
            if fr["points"]:
                ax.plot(arr(fr["phase"]), arr(fr["height"]), "^", ms=5, mfc="red", mec="white", mew=0.8,
                        label="shock front")
            if imp is not None:
                ax.axvline(imp, color="c", ls=":", lw=1.2, label="impact")
            ax.set_ylim(0, ztop)
            ax.set_xlim(pe[0], pe[-1])
            ax.set_title(f"{inp['label']}: {title}", fontsize=10)
            ax.set_xlabel("phase ft")
            ax.set_ylabel("height z (σ)")
            if j == 0 and c == 0:
                ax.legend(fontsize=7, loc="upper right", facecolor="0.6")
    fig.tight_layout()
    page.figure(fig, "spacetime", "Phase-resolved profiles over one cycle (colour: value in each phase and z bin). "
                "White line: the plate surface z_p = A[1 − cos 2π ft]; red triangles: the shock front heights used for "
                "its speed; dotted line: the impact phase. " + MASK_NOTE)

    # ---- plate pressure and centre of mass
    page.h(2, "Plate pressure and centre of mass", "pressure")
    fig, axes = plt.subplots(len(groups), 2, figsize=(12.5, 3.3 * len(groups) + 0.5), squeeze=False)
    for r, g in enumerate(groups):
        axp, axc = axes[r]
        for j in members(g):
            inp, pr = inputs[j], profs[j]
            c = inp["_colour"]
            if "plate_pressure" in pr and "phase_fine" in pr:
                x, y = pr["phase_fine"], pr["plate_pressure"]
                axp.plot(x, y, "-", color=c, lw=1.3, label=inp["label"])
                if "plate_pressure_err" in pr:
                    e = pr["plate_pressure_err"]
                    axp.fill_between(x, y - e, y + e, color=c, alpha=0.25, lw=0)
            imp = inp["diagnostics"]["impact"]["phase"]["value"]
            if imp is not None:
                axp.axvline(imp, color=c, ls=":", lw=1.2)
            zc = pr.get("z_cm")
            zce = pr.get("z_cm_err")
            if zc is None:
                zc = arr(inp["diagnostics"]["layer"]["z_cm"])
                zce = arr(inp["diagnostics"]["layer"]["z_cm_err"]) if inp["diagnostics"]["layer"]["z_cm_err"] else None
            if inp["role"] == "md":
                axc.errorbar(pr["phase"], zc, yerr=zce, fmt="o", ms=3, color=c, capsize=0, label=inp["label"])
            else:
                axc.plot(pr["phase"], zc, "-", color=c, lw=1.5, label=inp["label"])
        fine = np.linspace(0, 1, 300)
        if members(g):
            axc.plot(fine, plate_z(inputs[members(g)[0]], fine), color="0.5", ls="--", lw=1, label="plate surface")
        axp.set_title(f"{g}: plate pressure (dotted: impact phase)", fontsize=10)
        axp.set_xlabel("phase ft")
        axp.set_ylabel("pressure on the plate (mg/σ²)")
        axc.set_title(f"{g}: centre of mass of the layer", fontsize=10)
        axc.set_xlabel("phase ft")
        axc.set_ylabel("z_cm (σ)")
        for ax in (axp, axc):
            ax.set_xlim(0, 1)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
    fig.tight_layout()
    page.figure(fig, "pressure_com", "Left: force per area on the plate against phase (MD: band of one standard "
                "error). Right: the layer's centre-of-mass height as stored in each file (MD with error bars), "
                "with the plate surface for reference.")

    # ---- shock front
    page.h(2, "Shock front", "front")
    fig, axes = plt.subplots(1, 2, figsize=(12.5, 4.0))
    for inp in inputs:
        fr = inp["diagnostics"]["front"]
        if not fr["points"]:
            continue
        t = arr(fr["time"])
        t0 = inp["diagnostics"]["impact"]["phase"]["value"] / inp["frequency"]
        h = arr(fr["height_above_plate"])
        he = arr(fr["height_err"])
        c = inp["_colour"]
        style = dict(fmt="o", ms=4, capsize=0) if inp["role"] == "md" else dict(fmt="s", ms=4, mfc="none", capsize=0)
        axes[0].errorbar(t - t0, h, yerr=None if np.all(np.isnan(he)) else he, color=c, label=inp["label"], **style)
        U = inp["diagnostics"]["scalars"]["front_speed_plate"]["value"]
        if U is not None and len(t) >= 2:
            b = np.mean(h) - U * np.mean(t - t0)
            tt = np.array([0.0, (t - t0).max()])
            axes[0].plot(tt, b + U * tt, "-", color=c, lw=1, alpha=0.8)
        axes[1].plot(t - t0, arr(fr["mach"]), "o-" if inp["role"] == "md" else "s--", color=c, ms=4,
                     label=inp["label"])
    axes[0].set_xlabel("time since the impact (√(σ/g))")
    axes[0].set_ylabel("front height above the plate (σ)")
    axes[0].set_title("Front height (plate frame) and least-squares line", fontsize=10)
    axes[1].set_xlabel("time since the impact (√(σ/g))")
    axes[1].set_ylabel("Mach number (U − w_ahead) / c_ahead")
    axes[1].set_title("Mach number at each tracked phase", fontsize=10)
    for ax in axes:
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.tight_layout()
    page.figure(fig, "front", "The shock front from the impact until it leaves the layer. Left: its height above "
                "the plate, with the least-squares line whose slope is the plate-frame front speed. Right: the "
                "Mach number per phase with the fitted speed and the state ahead of the front at that phase.")
    page.p("Front definition: " + inputs[0]["diagnostics"]["front_definition"] + ".", "note")

    rows = []
    order = list(inputs[0]["diagnostics"]["scalars"].keys())
    for name in order:
        row = [NAMES.get(name, name), UNITS.get(name, "")]
        for inp in inputs:
            e = inp["diagnostics"]["scalars"][name]
            row.append(fmt_pm(e["value"], e["err"]))
        rows.append(row)
    rows.append(["front: phases tracked", ""] + [str(i["diagnostics"]["front"]["points"]) for i in inputs])
    rows.append(["front speed fit error (plate frame)", "√(gσ)"] +
                [fmt_num(i["diagnostics"]["front_speed_plate_fit_se"]) for i in inputs])
    rows.append(["peak plate pressure", "mg/σ²"] + [fmt_num(i["diagnostics"]["impact"]["pressure_max"]) for i in inputs])
    page.h(3, "Shock diagnostics", "diagnostics")
    page.table(["diagnostic", "unit"] + [i["label"] for i in inputs], rows)
    items = []
    for inp in inputs:
        d = inp["diagnostics"]
        txt = f"<li><b>{esc(inp['label'])}</b>: front tracking stopped: {esc(d['front']['stop_reason'])}. "
        txt += f"Errors: {esc(d['error_method'])}."
        if d["notes"]:
            txt += " Notes: " + esc("; ".join(d["notes"])) + "."
        items.append(txt + "</li>")
    page.raw('<ul class="note">' + "".join(items) + "</ul>")

    # ---- comparisons
    page.h(2, "Comparison metrics", "metrics")
    if not comps:
        page.p("No comparisons: the inputs hold no MD/continuum pair within a friction group and no two groups "
               "of one engine.", "note")
    else:
        page.table(["comparison (A against reference B)", "kind", "mean E_ν", "max E_ν", "mean E_T", "max E_T",
                    "largest deviation (σ_err)", "where", "grids"],
                   [[c["title"], c["kind"], fmt_num(c["summary"]["E_nu_mean"]), fmt_num(c["summary"]["E_nu_max"]),
                     fmt_num(c["summary"]["E_T_mean"]), fmt_num(c["summary"]["E_T_max"]), fmt_num(c["summary"]["max_dev"]),
                     (f"{c['summary']['max_dev_field']} at ft = {fmt_num(c['summary']['max_dev_phase'])}, "
                      f"z = {fmt_num(c['summary']['max_dev_z'])}") if c["summary"]["max_dev"] is not None else "—",
                     ("resampled" if c["resampled_z"] or c["resampled_phase"] else "same") +
                     f", z ∈ [{fmt_num(c['z_lo'])}, {fmt_num(c['z_hi'])}]"] for c in comps])
        page.p("E_ν = ∫|ν_A − ν_B| dz / ∫ν_B dz and E_T = ∫ν_B |T_A − T_B| dz / ∫ν_B T_B dz per phase (B: the MD "
               "input, or the first friction group); deviation = |x_A − x_B| / √(err_A² + err_B²), largest over "
               "bins, phases and x ∈ {ν, T}.", "note")
        fig, axes = plt.subplots(1, 3, figsize=(14.5, 4.0))
        for i, c in enumerate(comps):
            pp = c["per_phase"]
            ph = arr(pp["phase"])
            col = colours[i % len(colours)]
            ls = "-" if c["kind"] == "md_vs_continuum" else "--"
            axes[0].plot(ph, arr(pp["E_nu"]), ls, color=col, marker=".", label=c["title"])
            axes[1].plot(ph, arr(pp["E_T"]), ls, color=col, marker=".", label=c["title"])
            dn, dt = arr(pp["max_dev_nu"]), arr(pp["max_dev_T"])
            if np.any(np.isfinite(dn)) or np.any(np.isfinite(dt)):
                axes[2].semilogy(ph, dn, ls, color=col, marker="o", ms=3)
                axes[2].semilogy(ph, dt, ls, color=col, marker="x", ms=4, alpha=0.6)
        axes[0].set_ylabel("E_ν (relative)")
        axes[0].set_title("Density error per phase", fontsize=10)
        axes[1].set_ylabel("E_T (relative)")
        axes[1].set_title("Temperature error per phase (ν_B-weighted)", fontsize=10)
        axes[2].set_ylabel("largest |A − B| / combined error")
        axes[2].set_title("Largest local deviation per phase", fontsize=10)
        for ax in axes:
            ax.set_xlabel("phase ft")
            ax.set_xlim(0, 1)
            ax.grid(alpha=0.3)
        # One legend for the comparisons, below the panels, so that no curve hides behind it.
        handles, labels = axes[0].get_legend_handles_labels()
        fig.tight_layout(rect=(0, 0.06 + 0.035 * ((len(comps) + 1) // 2), 1, 1))
        fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8, frameon=False)
        page.figure(fig, "metrics", "Comparison metrics against phase: solid lines MD against continuum, dashed "
                    "lines frictional against frictionless (same engine). Right: the largest deviation over z in "
                    "units of the combined standard error (only where an input has errors; ν circles, T crosses).")
        for c in comps:
            page.h(3, c["title"])
            if c["notes"]:
                page.raw('<ul class="note">' + "".join(f"<li>{esc(x)}</li>" for x in c["notes"]) + "</ul>")
            rows = []
            for d in c["diagnostics"]:
                z = (abs(d["diff"]) / d["err"]) if (d["diff"] is not None and d["err"]) else None
                rows.append([NAMES.get(d["name"], d["name"]), UNITS.get(d["name"], ""), fmt_pm(d["a"], d["a_err"]),
                             fmt_pm(d["b"], d["b_err"]), fmt_pm(d["diff"], d["err"]), fmt_num(z, 3)])
            page.table(["diagnostic", "unit", f"A: {c['a_label']}", f"B: {c['b_label']}", "A − B", "|A − B| / err"], rows)
            pp = c["per_phase"]
            prow = []
            for k in range(len(pp["phase"])):
                prow.append([fmt_num(pp["phase"][k]), fmt_num(pp["E_nu"][k]), fmt_num(pp["E_T"][k]),
                             fmt_num(pp["max_dev_nu"][k]), fmt_num(pp["max_dev_nu_z"][k]), fmt_num(pp["max_dev_T"][k]),
                             fmt_num(pp["max_dev_T_z"][k]), fmt_num(pp["dz_cm"][k]), fmt_num(pp["dspread"][k]),
                             fmt_num(pp["dropped_weight_T"][k])])
            tab = table_html(["ft", "E_ν", "E_T", "max dev ν", "at z (σ)", "max dev T", "at z (σ)", "Δz_cm (σ)",
                              "Δspread (σ)", "T weight dropped"], prow)
            page.raw(f"<details><summary>Per-phase metrics ({len(prow)} phases)</summary>{tab}</details>")

    # ---- optional: run cost against error
    bench = M.get("benchmark")
    if isinstance(bench, list) and bench:
        page.h(2, "Run time against error", "benchmark")
        # A series named like an input (the main job's) takes that input's colour, as in every other figure.
        by_label = {inp["label"]: inp["_colour"] for inp in inputs}
        draw_benchmark(page, bench, colours, by_label)

    # ---- run statistics
    page.h(2, "Run statistics", "stats")
    cats = [("Collision rates (per grain per cycle)", lambda k: k.startswith("collisions_per_grain")),
            ("Energy", lambda k: any(s in k for s in ("ke", "energy", "sticking", "dissip"))),
            ("Run cost", lambda k: any(s in k for s in ("seconds", "events", "collisions", "solver_", "bytes", "cycles",
                                                        "steps", "ranks", "cells", "blocks")))]
    allkeys = sorted({k for i in inputs for k in i["stats"]})
    used = set()
    for title, pred in cats:
        keys = [k for k in allkeys if k not in used and pred(k)]
        used.update(keys)
        if keys:
            page.h(3, title)
            page.table(["quantity"] + [i["label"] for i in inputs],
                       [[k] + [fmt_num(i["stats"].get(k)) for i in inputs] for k in keys])
    rest = [k for k in allkeys if k not in used]
    if rest:
        page.h(3, "Other run scalars")
        page.table(["quantity"] + [i["label"] for i in inputs], [[k] + [fmt_num(i["stats"].get(k)) for i in inputs] for k in rest])
    tkeys = sorted({k for i in inputs for k in i["stats_text"]})
    if tkeys:
        page.h(3, "Run settings")
        page.table(["setting"] + [i["label"] for i in inputs], [[k] + [i["stats_text"].get(k, "—") for i in inputs] for k in tkeys],
                   cls="")

    # ---- how to make this page again
    rep = M.get("reproduce") or {}
    page.h(2, "Reproduce", "reproduce")
    page.p(f"Made by granshock {rep.get('granshock_version', M.get('granshock_version', '?'))} on "
           f"{rep.get('host', '?')} at {rep.get('date', '?')} (UTC).", "note")
    cmds = rep.get("commands") or []
    if cmds:
        page.raw('<pre class="reproduce">' + esc("\n".join(cmds)) + "</pre>")
    else:
        page.p("The command lines were not recorded.", "note")

    # ---- definitions
    page.h(2, "Definitions", "definitions")
    page.raw("<dl>" + "".join(f"<dt><code>{esc(k)}</code></dt><dd>{esc(v)}</dd>" for k, v in M["definitions"].items()) + "</dl>")
    page.p("All numbers on this page are in metrics.json next to it (null where undefined).", "note")

    page.parts[toc_at] = toc_html([(2, "Verdict", "verdict")] + page.toc)

    doc = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
           f"<title>{esc(M.get('title', 'granshock report'))}</title><style>{CSS}</style></head><body>\n"
           + "\n".join(page.parts) + "\n</body></html>\n")
    fd, tmp = tempfile.mkstemp(prefix=".index.html.", dir=outdir)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(doc)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, os.path.join(outdir, "index.html"))
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.stderr.write("usage: make_report.py DIR (DIR holds metrics.json)\n")
        sys.exit(2)
    main(sys.argv[1])
