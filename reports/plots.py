#!/usr/bin/env python3
"""Draws the report's figures as PNG files.

Called by `bafflebench report` as: plots.py --data <plot_data.json> --out <dir>.
plot_data.json (written by the report) lists the finished results files ("files": case -> path)
and the points that need the published tables or the jet model (Fig. 5, 13, 15, 16), evaluated
in C++ so the model equations are not written twice. Time series (Fig. 2, 4, 6, 8) are read
from the HDF5 files directly (layout: experiments/RESULTS_FORMAT.md). The Pareto plots of the
trade study ("tradeoff": per case the done rungs and the front, chosen in C++) are written as
tradeoff-<case>.png.

Writes <out>/<id>.png and <out>/manifest.json: a list of {id, title, file, reason}; a figure
whose data are absent has an empty file and a reason.
"""
import argparse
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MARKERS = {7: "o", 8: "s", 10: "^", 12.5: "D", 14: "v", 16: "P"}


def open_case(files, name):
    """The h5py.File of a finished case, or None."""
    path = files.get(name)
    if not path or not os.path.exists(path):
        return None
    f = h5py.File(path, "r")
    if int(f.attrs.get("complete", 0)) != 1:
        f.close()
        return None
    return f


def series(f, name):
    if f is None or ("timeseries/" + name) not in f:
        return None
    return f["timeseries/" + name][()]


def row_force(f, part):
    """(t, F) of a row force part ("R1_total", "R1_static", "R1_d8", ...): the interval means the
    metrics read (mean/, at the comparison interval) when the file has them, else the
    instantaneous samples (force/, files of earlier probes)."""
    y = series(f, "mean/" + part)
    if y is not None and series(f, "mean/t") is not None:
        return series(f, "mean/t"), y
    y = series(f, "force/" + part)
    return (series(f, "t"), y) if y is not None else (None, None)


def save(fig, out, pid):
    path = os.path.join(out, pid + ".png")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return pid + ".png"


def fig2(files, out):
    cases = ["mono-d10-a35-free", "mono-d10-a35-baffle"]
    fs = [open_case(files, c) for c in cases]
    have = [f for f in fs if f is not None and "timeseries/energy/E_k" in f]
    if not have:
        return None, "needs mono-d10-a35-free/-baffle with the energy ledger"
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, f, c in zip(axes, fs, cases):
        ax.set_title(("a " if c.endswith("free") else "b ") + c)
        if f is None or "timeseries/energy/E_k" not in f:
            ax.text(0.5, 0.5, "not run", ha="center", transform=ax.transAxes)
            continue
        t = series(f, "t")
        e0 = float(f["timeseries/energy"].attrs.get("E_0", 1.0)) or 1.0
        for k in ["E_p", "E_k", "E_d_pp", "E_d_pf", "E_d_pb", "E_r"]:
            y = series(f, "energy/" + k)
            if y is not None:
                ax.plot(t, y / e0, label=k)
        ax.set_xlabel("t (s)")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("E / E_0")
    # Published end values quoted in the text for Fig. 2.
    axes[0].axhline(0.12, ls=":", c="gray")
    axes[0].axhline(0.39, ls=":", c="gray")
    axes[1].axhline(0.43, ls=":", c="gray")
    axes[1].axhline(0.31, ls=":", c="gray")
    return save(fig, out, "fig2"), ""


def fig4(files, out):
    f7 = open_case(files, "mono-d7-a35-baffle")
    f16 = open_case(files, "mono-d16-a35-baffle")
    if series(f7, "force/R1_total") is None and series(f16, "force/R1_total") is None:
        return None, "needs mono-d7-a35-baffle or mono-d16-a35-baffle force series"
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, f, c in zip(axes, [f7, f16], ["7 mm, 35°", "16 mm, 35° (paper's inset)"]):
        ax.set_title(c)
        raw = series(f, "force/R1_total")
        if raw is None:
            ax.text(0.5, 0.5, "not run", ha="center", transform=ax.transAxes)
            continue
        ax.plot(series(f, "t"), raw, lw=0.4, c="0.7", label="instantaneous samples")
        tm, mean = row_force(f, "R1_total")
        if series(f, "mean/R1_total") is not None:
            ax.step(tm, mean, where="post", lw=0.7, c="C0", label="interval mean")
        if series(f, "mean/R1_smoothed") is not None:
            ax.plot(tm, series(f, "mean/R1_smoothed"), c="C3",
                    label="5-pt smoothed interval mean (Tables 6, 8)")
        elif series(f, "force/R1_smoothed") is not None:
            ax.plot(series(f, "t"), series(f, "force/R1_smoothed"), c="C3", label="smoothed")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("F on R1 (N)")
        ax.legend(fontsize=7)
    return save(fig, out, "fig4"), ""


def fig5(data, out):
    pts = data.get("fig5", [])
    if not [p for p in pts if p["who"] == "ours"]:
        return None, "no finished mono baffle case with its free case"
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, row in zip(axes, ["R1", "R2"]):
        for who, fill in [("published", "none"), ("ours", None)]:
            for d, m in MARKERS.items():
                sel = [p for p in pts if p["who"] == who and p["row"] == row and p["d"] == d]
                if not sel:
                    continue
                kw = dict(marker=m, ls="", label=f"{who} {d:g} mm")
                if fill == "none":
                    kw.update(mfc="none", c="k")
                ax.plot([p["N_Fr"] for p in sel], [p["F"] for p in sel], **kw)
        ax.set_title(("a " if row == "R1" else "b ") + "peak force on " + row)
        ax.set_xlabel("N_Fr")
        ax.set_ylabel("F_peak (N)")
        ax.legend(fontsize=6, ncol=2)
    return save(fig, out, "fig5"), ""


def fig3(data, out):
    """Fig. 3: per mono pair, a the baffle-minus-free E_d^{p-p} increase and E_d^{p-f} decrease,
    b the peak of E_d^{p-b}, all /E_0, against the free flow's N_Fr; the claims' bands shaded."""
    pts = data.get("fig3", [])
    if not pts:
        return None, "no finished mono baffle + free pair with the energy ledger"
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    bands = data.get("fig3_bands", [])
    for ax, keys in [(axes[0], [("pp_increase", "E_d^{p-p} increase", "o"),
                                ("pf_decrease", "E_d^{p-f} decrease", "s")]),
                     (axes[1], [("pb_peak", "E_d^{p-b} peak", "^")])]:
        for b in bands:
            if b["panel"] in [k for k, _, _ in keys]:
                ax.axhspan(b["lower"], b["upper"], color="0.88", zorder=0)
                ax.text(0.99, b["upper"], b["id"], fontsize=6, ha="right", va="bottom",
                        transform=ax.get_yaxis_transform(), color="0.4")
        for key, label, marker in keys:
            for d in MARKERS:
                sel = [p for p in pts if p.get("d") == d and key in p]
                if sel:
                    ax.plot([p["N_Fr"] for p in sel], [p[key] for p in sel], ls="",
                            marker=marker, mfc="none" if key == "pf_decrease" else None,
                            label=f"{label}, {d:g} mm")
        ax.set_xlabel("N_Fr (free flow)")
        ax.set_ylabel("/ E_0")
        ax.legend(fontsize=6, ncol=2)
    axes[0].set_title("a  baffle minus free (grey: the claimed 5-40 % range)", fontsize=9)
    axes[1].set_title("b  peak E_d^{p-b} / E_0 (grey: the claimed 0.5-2.5 %)", fontsize=9)
    return save(fig, out, "fig3"), ""


def fig7(files, data, out):
    """Fig. 7: bidisperse peak forces against N_Fr, bounded by the 8 and 16 mm flows (a R1, b R2),
    and the raw force histories of PSD1-6 at one slope (c R1, d R2)."""
    pts = data.get("fig7", [])
    bi = [p for p in pts if p["family"] == "bi" and p["who"] == "ours"]
    slopes = sorted({p["slope"] for p in bi}, key=lambda a: (a != 35, a))
    if not bi:
        return None, "no finished bidisperse baffle + free pair"
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    cmap = plt.get_cmap("viridis")
    for ax, row in zip(axes[0], ["R1", "R2"]):
        for d, ls in [(8, "--"), (16, "-")]:
            for who, c in [("published", "0.5"), ("ours", "k")]:
                sel = sorted([p for p in pts if p.get("d") == d and p["who"] == who
                              and p["row"] == row], key=lambda p: p["N_Fr"])
                if sel:
                    ax.plot([p["N_Fr"] for p in sel], [p["F"] for p in sel], ls=ls, c=c,
                            lw=0.8, label=f"{d} mm, {who}")
        for k in range(1, 7):
            psd = f"PSD{k}"
            for who, fill in [("published", False), ("ours", True)]:
                sel = [p for p in pts if p["psd"] == psd and p["who"] == who
                       and p["row"] == row]
                if sel:
                    colour = cmap((k - 1) / 5)
                    ax.plot([p["N_Fr"] for p in sel], [p["F"] for p in sel], ls="", marker="o",
                            c=colour, mfc=colour if fill else "none",
                            label=psd if who == "ours" else None)
        ax.set_title(f"{'a' if row == 'R1' else 'b'}  smoothed peak on {row} "
                     "(open: Table 8; filled: ours; lines: 8 and 16 mm)", fontsize=8)
        ax.set_xlabel("N_Fr")
        ax.set_ylabel("F_peak (N)")
        ax.legend(fontsize=6, ncol=2)
    slope = slopes[0]
    for ax, row in zip(axes[1], ["R1", "R2"]):
        drawn = False
        for k in range(1, 7):
            f = open_case(files, f"bi-psd{k}-a{slope:g}-baffle")
            y = series(f, f"force/{row}_total")
            if y is not None:
                ax.plot(series(f, "t"), y, lw=0.5, c=cmap((k - 1) / 5), label=f"PSD{k}")
                drawn = True
        if not drawn:
            ax.text(0.5, 0.5, "no force series", ha="center", transform=ax.transAxes)
        ax.set_title(f"{'c' if row == 'R1' else 'd'}  raw force on {row}, {slope:g}°", fontsize=8)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("F (N)")
        ax.legend(fontsize=6, ncol=3)
    return save(fig, out, "fig7"), ""


def fig6(files, out):
    cases = ["mono-d7-a25-baffle", "mono-d7-a45-baffle", "mono-d16-a25-baffle",
             "mono-d16-a45-baffle"]
    fs = [open_case(files, c) for c in cases]
    if all(series(f, "force/R1_static") is None for f in fs):
        return None, "needs mono-d7/d16 a25/a45 baffle cases with the static/dynamic split"
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for ax, f, c in zip(axes.flat, fs, cases):
        ax.set_title(c)
        if series(f, "force/R1_static") is None:
            ax.text(0.5, 0.5, "not run", ha="center", transform=ax.transAxes)
            continue
        for k, lab in [("R1_total", "total"), ("R1_static", "static"),
                       ("R1_dynamic", "dynamic")]:
            t, y = row_force(f, k)
            if y is not None:
                ax.plot(t, y, lw=0.7, label=lab)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("F on R1 (N)")
        ax.legend(fontsize=7)
    return save(fig, out, "fig6"), ""


def fig8(files, out):
    cases = ["bi-psd2-a45-baffle", "bi-psd4-a45-baffle", "bi-psd5-a45-baffle",
             "bi-psd6-a45-baffle"]
    fs = [open_case(files, c) for c in cases]
    if all(series(f, "force/R1_d8") is None for f in fs):
        return None, "needs bi-psd{2,4,5,6}-a45-baffle with the species split"
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for ax, f, c in zip(axes.flat, fs, cases):
        ax.set_title(c)
        if series(f, "force/R1_d8") is None:
            ax.text(0.5, 0.5, "not run", ha="center", transform=ax.transAxes)
            continue
        for k, lab in [("R1_d8", "8 mm"), ("R1_d16", "16 mm")]:
            t, y = row_force(f, k)
            if y is not None:
                ax.plot(t, y, lw=0.7, label=lab)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("F on R1 (N)")
        ax.legend(fontsize=7)
    return save(fig, out, "fig8"), ""


def parity(ax, pts, key_model, label_model):
    lo, hi = 1e9, -1e9
    for who, mfc in [("published", "none"), ("ours", None)]:
        for d, m in MARKERS.items():
            sel = [p for p in pts if p["who"] == who and p.get("d") == d and key_model in p]
            if not sel:
                continue
            x = [p[key_model] for p in sel]
            y = [p["measured"] for p in sel]
            kw = dict(marker=m, ls="", label=f"{who} {d:g} mm")
            if mfc == "none":
                kw.update(mfc="none", c="k")
            ax.plot(x, y, **kw)
            lo, hi = min(lo, *x, *y), max(hi, *x, *y)
    if hi > lo:
        ax.plot([lo, hi], [lo, hi], "k-", lw=0.5)
    ax.set_xlabel("model, " + label_model)
    ax.set_ylabel("measured")
    ax.legend(fontsize=6, ncol=2)


def fig13(data, out):
    a, b = data.get("fig13a", []), data.get("fig13b", [])
    if not [p for p in a + b if p["who"] == "ours"]:
        return None, "no finished mono baffle + free pair"
    have_fit = data.get("have_fit", False)
    ncol = 2 if have_fit else 1
    fig, axes = plt.subplots(2, ncol, figsize=(5 * ncol, 8), squeeze=False)
    parity(axes[0][0], a, "model_published", "published coefficients")
    axes[0][0].set_title("a  h_r,max / h_f,max (Eq. 18)")
    parity(axes[1][0], b, "model_published_a0", "published, alpha_0 = 9.3 N^-1.9")
    phis = sorted({p.get("phi_f") for p in b if p["who"] == "published" and p.get("phi_f")})
    note = f" (published points: phi_f = {phis[0]:g} assumed)" if phis else ""
    axes[1][0].set_title("b  alpha_dyn (Eq. 9)" + note, fontsize=9 if note else None)
    if have_fit:
        parity(axes[0][1], a, "model_ours", "our coefficients")
        src = data.get("fit_source") or "?"
        axes[0][1].set_title(f"a  h_r/h_f, fit.json coefficients (fitted to: {src})", fontsize=9)
        parity(axes[1][1], b, "model_ours", "our coefficients")
        axes[1][1].set_title(f"b  alpha_dyn, fit.json coefficients (fitted to: {src})", fontsize=9)
    return save(fig, out, "fig13"), ""


def fig15(data, out):
    pts = data.get("fig15", [])
    if not [p for p in pts if p["who"] == "ours"]:
        return None, "no finished bi baffle + free pair"
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for c in data.get("fig15_curves", []):
        n = [q[0] for q in c["points"]]
        axes[0].plot(n, [q[1] for q in c["points"]], label=f"model {c['d']:g} mm")
        axes[1].plot(n, [q[2] for q in c["points"]], label=f"model {c['d']:g} mm")
    for who, kw in [("published", dict(mfc="none", c="k", marker="o")),
                    ("ours", dict(marker="s", c="C3"))]:
        sel = [p for p in pts if p["who"] == who and "measured" in p]
        axes[0].plot([p["N_Fr"] for p in sel], [p["measured"] for p in sel], ls="", label=who,
                     **kw)
        sel = [p for p in pts if p["who"] == who and "alpha" in p]
        if sel:
            axes[1].plot([p["N_Fr"] for p in sel], [p["alpha"] for p in sel], ls="", label=who,
                         **kw)
    axes[0].set_title("a  h_r,max / h_f,max (bi)")
    axes[1].set_title("b  alpha_dyn (bi)")
    for ax in axes:
        ax.set_xlabel("N_Fr")
        ax.legend(fontsize=7)
    return save(fig, out, "fig15"), ""


def fig16(data, out):
    pts = data.get("fig16", [])
    if not [p for p in pts if p["who"] == "ours"]:
        return None, "no finished mono baffle + free pair with h_f_fro"
    fig, ax = plt.subplots(figsize=(5, 4))
    parity(ax, pts, "model_published", "Eq. 18 with N'_Fr")
    ax.set_title("h_r,max / h_f,fro")
    return save(fig, out, "fig16"), ""


QUANTITY_LABELS = {"u_f_max": "u_f,max", "h_f_max": "h_f,max", "h_f_fro": "h_f,fro",
                   "N_Fr": "N_Fr", "N_Fr_prime": "N'_Fr", "F_peak R1": "F R1", "F_peak R2": "F R2",
                   "h_r_peak R1": "h_r R1", "h_r_peak R2": "h_r R2"}
QUANTITY_MARKERS = ["o", "s", "D", "^", "v"]


def plain_log_ticks(ax):
    """Plain numbers on both log axes (no 2x10^-2 labels that overlap): 1, 2, 5 per decade, or
    three round numbers when the axis spans less than a factor of 4 (the log locator would fall
    back to a tick every quarter unit)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, MaxNLocator, NullFormatter
    for axis, (lo, hi) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        narrow = lo > 0 and hi / lo < 4
        axis.set_major_locator(MaxNLocator(nbins=3) if narrow else
                               LogLocator(base=10, subs=(1, 2, 5)))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())


def parity_panel(ax, sel, norm, cmap):
    """One quantity family: ours against published on log axes, each quantity's band shaded."""
    import numpy as np
    quantities = []
    for p in sel:
        if p["quantity"] not in quantities:
            quantities.append(p["quantity"])
    lo = min(min(p["published"], p["ours"]) for p in sel)
    hi = max(max(p["published"], p["ours"]) for p in sel)
    lo, hi = lo / 1.3, hi * 1.3
    for q in quantities:
        qs = [p for p in sel if p["quantity"] == q]
        rel, ab = qs[0].get("rel"), qs[0].get("abs")
        if rel is None and ab is None:
            continue
        x = np.geomspace(min(p["published"] for p in qs) / 1.25,
                         max(p["published"] for p in qs) * 1.25, 60)
        half = np.maximum(x * (rel or 0.0), ab or 0.0)
        ax.fill_between(x, np.maximum(x - half, lo / 10), x + half, color="0.82", lw=0, zorder=0)
        # The noise band: |ours / published - 1| <= 2 sigma_d, the median sigma_d of the
        # quantity's cells (the rounding term varies a little from cell to cell).
        sd = sorted(p["sigma_d"] for p in qs if p.get("sigma_d") is not None)
        if sd:
            two = 2 * sd[len(sd) // 2]
            ax.plot(x, x * (1 + two), c="C0", lw=0.5, ls="--", zorder=1)
            ax.plot(x, np.maximum(x * (1 - two), lo / 10), c="C0", lw=0.5, ls="--", zorder=1)
    ax.plot([lo, hi], [lo, hi], c="0.3", lw=0.6, zorder=1)
    for k, q in enumerate(quantities):
        qs = [p for p in sel if p["quantity"] == q]
        for fam, filled in [("mono", True), ("bi", False)]:
            fs = [p for p in qs if p["family"] == fam]
            if not fs:
                continue
            colours = [cmap(norm(p["slope"])) for p in fs]
            # Error bars: ours ± one run's sigma (the noise model), where there is one.
            eb = [p for p in fs if p.get("sigma") is not None]
            if eb:
                ax.errorbar([p["published"] for p in eb], [p["ours"] for p in eb],
                            yerr=[p["ours"] * p["sigma"] for p in eb], fmt="none",
                            ecolor="0.55", elinewidth=0.5, capsize=0, zorder=1.5)
            ax.scatter([p["published"] for p in fs], [p["ours"] for p in fs], s=22,
                       marker=QUANTITY_MARKERS[k % len(QUANTITY_MARKERS)],
                       c=colours if filled else "none", edgecolors=colours, linewidths=0.9,
                       zorder=2, label=f"{QUANTITY_LABELS.get(q, q)} ({fam})")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    plain_log_ticks(ax)
    ax.legend(fontsize=6, loc="upper left", handletextpad=0.2, borderpad=0.3, labelspacing=0.2)
    within = sum(1 for p in sel if p["status"] == "pass")
    consistent = sum(1 for p in sel if p.get("noise_verdict") == "consistent")
    judged = sum(1 for p in sel if p.get("noise_verdict") in ("consistent", "differs"))
    return within, consistent, judged


def parity_axes(ax, sel, norm, cmap, title, narrow=False):
    """Draws `sel` on `ax` with its title (on two lines for a narrow axes) and labels."""
    within, consistent, judged = parity_panel(ax, sel, norm, cmap)
    brk = "\n" if narrow else " "  # a narrow axes: title and each count on a line of its own
    noise = f";{brk}{consistent} of {judged} within 2σ" if judged else ""
    ax.set_title(f"{title}:" + brk + f"{within} of {len(sel)} within band{noise}",
                 fontsize=8.5)
    ax.set_xlabel("published", fontsize=8)
    ax.set_ylabel("ours", fontsize=8)
    ax.tick_params(labelsize=7)


def parity_fig(data, out):
    """The first screen: ours against published for every compared cell of Tables 3-8, one panel
    per quantity family, the tolerance band shaded, colour by slope (filled mono, open bi). Flow
    depth and speed differ by two decades: their panel holds them side by side."""
    par = data.get("parity", {})
    pts = par.get("points", [])
    if not pts:
        return None, "no table cell compared yet (no finished case with a published counterpart)"
    from matplotlib.colors import Normalize
    from matplotlib.gridspec import GridSpec, GridSpecFromSubplotSpec
    norm, cmap = Normalize(vmin=25, vmax=45), plt.get_cmap("viridis")
    fig = plt.figure(figsize=(7.8, 6.6))
    grid = GridSpec(2, 2, figure=fig, left=0.08, right=0.89, bottom=0.07, top=0.87,
                    wspace=0.28, hspace=0.38)
    for k, panel in enumerate(par.get("panels", [])):
        sel = [p for p in pts if p["panel"] == panel]
        cell = grid[k // 2, k % 2]
        if not sel:
            ax = fig.add_subplot(cell)
            ax.set_title(f"{panel}: no cell compared", fontsize=8.5)
            ax.text(0.5, 0.5, "not run", ha="center", va="center", transform=ax.transAxes)
            ax.set_xticks([])
            ax.set_yticks([])
            continue
        depth = [p for p in sel if p["quantity"].startswith("h_f")]
        speed = [p for p in sel if p["quantity"].startswith("u_f")]
        if depth and speed and len(depth) + len(speed) == len(sel):
            sub = GridSpecFromSubplotSpec(1, 2, subplot_spec=cell, wspace=0.45)
            parity_axes(fig.add_subplot(sub[0]), depth, norm, cmap, "flow depth", True)
            parity_axes(fig.add_subplot(sub[1]), speed, norm, cmap, "flow speed", True)
        else:
            parity_axes(fig.add_subplot(cell), sel, norm, cmap, panel)
    fig.suptitle("Ours against the paper's Tables 3-8 (grey: tolerance band; line: equality; "
                 "filled: mono, open: bi)", fontsize=8.5)
    cax = fig.add_axes([0.915, 0.15, 0.018, 0.7])
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), cax=cax).set_label(
        "slope (°)", fontsize=8)
    cax.tick_params(labelsize=7)
    path = os.path.join(out, "parity.png")
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return "parity.png", ""


LADDER_COLOURS = {"reference": "k", "young": "C0", "dt": "C1", "width": "C2", "skin": "C3",
                  "sampling": "C4", "realisation": "C7", "end": "C9", "profile": "C6"}


def tradeoff_fig(study, out, pid):
    """Pareto plot of one trade study: wall time against max headline |error|, both log.

    The report chose the rungs (done, with a wall time and an error) and the front; a rung whose
    error is 0 (the reference against itself) is drawn at the bottom of the axis."""
    rungs = study.get("rungs", [])
    if not rungs:
        return None, "no done rung with a wall time and an error"
    positive = [r["max_error_pct"] for r in rungs if r["max_error_pct"] > 0]
    floor = min(positive) / 3 if positive else 0.01
    scatter = study.get("scatter_pct")
    if scatter:
        floor = min(floor, scatter / 3)

    def y(r):
        return max(r["max_error_pct"], floor)

    fig, ax = plt.subplots(figsize=(8, 5))
    by_name = {r["name"]: r for r in rungs}
    front = [by_name[n] for n in study.get("front", []) if n in by_name]
    if front:
        ax.step([r["wall_time"] for r in front], [y(r) for r in front], where="post", c="0.3",
                lw=1.2, zorder=1, label="Pareto front")
    if scatter:
        ax.axhline(scatter, ls=":", c="0.5", zorder=1, label="seed-to-seed scatter")
    seen = set()
    for r in rungs:
        ladder = r.get("ladder") or "?"
        colour = LADDER_COLOURS.get(ladder, "C8")
        marker, size = ("*", 16) if r.get("profile") else ("D", 8) if r.get("reference") else ("o", 7)
        ax.plot([r["wall_time"]], [y(r)], ls="", marker=marker, ms=size, c=colour,
                mec="k" if r.get("on_front") else colour, zorder=2,
                label=None if ladder in seen else ladder)
        seen.add(ladder)
        text = r["name"] + (" (0 %)" if r["max_error_pct"] <= 0 else "")
        ax.annotate(text, (r["wall_time"], y(r)), textcoords="offset points", xytext=(6, 4),
                    fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    top = max(max(y(r) for r in rungs), scatter or 0)
    ax.set_ylim(floor / 1.5, top * 1.8)
    walls = [r["wall_time"] for r in rungs]
    ax.set_xlim(min(walls) / 1.3, max(walls) * 1.6)
    # Plain numbers at 1, 2, 5 per decade (a narrow range has no power of ten inside it).
    plain_log_ticks(ax)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("max |relative error| over headline metrics (%)")
    ax.set_title(f"{study.get('case', '?')}: speed against accuracy "
                 f"(reference {study.get('reference', '?')})", fontsize=10)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=7, title="ladder (stars: profiles, black edge: on the front)",
              title_fontsize=7)
    return save(fig, out, pid), ""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    with open(args.data) as fh:
        data = json.load(fh)
    files = data.get("files", {})
    os.makedirs(args.out, exist_ok=True)
    figs = [
        ("parity", "Ours against published, every compared cell of Tables 3-8",
         lambda: parity_fig(data, args.out)),
        ("fig2", "Fig. 2 energy evolution, 10 mm, 35° (a free, b baffle; dotted: end values quoted in the text)", lambda: fig2(files, args.out)),
        ("fig3", "Fig. 3 energy dissipation, baffle against free flow, across N_Fr (a E_d^{p-p}, "
         "E_d^{p-f}; b E_d^{p-b})", lambda: fig3(data, args.out)),
        ("fig4", "Fig. 4 force on R1, raw and smoothed, 35°", lambda: fig4(files, args.out)),
        ("fig5", "Fig. 5 peak forces vs N_Fr (open: published Tables 6/3; filled: ours)",
         lambda: fig5(data, args.out)),
        ("fig6", "Fig. 6 static/dynamic split on R1", lambda: fig6(files, args.out)),
        ("fig7", "Fig. 7 bidisperse forces on R1 and R2 (peaks against N_Fr between the 8 and "
         "16 mm flows; raw histories)", lambda: fig7(files, data, args.out)),
        ("fig8", "Fig. 8 species split on R1 (bi, 45°)", lambda: fig8(files, args.out)),
        ("fig13", "Fig. 13 model verification (a run-up, b alpha_dyn)", lambda: fig13(data, args.out)),
        ("fig15", "Fig. 15 bidisperse flows vs model (8, 12, 16 mm)", lambda: fig15(data, args.out)),
        ("fig16", "Fig. 16 run-up normalised by frontal depth", lambda: fig16(data, args.out)),
    ]
    # One Pareto plot per trade study (points and front chosen by the report).
    for study in data.get("tradeoff", []):
        pid = "tradeoff-" + study.get("case", "unknown")
        figs.append((pid, "Pareto plot, " + study.get("case", "unknown"),
                     lambda study=study, pid=pid: tradeoff_fig(study, args.out, pid)))
    manifest = []
    for pid, title, fn in figs:
        try:
            f, reason = fn()
        except Exception as e:  # one broken figure must not take the others down
            f, reason = None, f"plotting failed: {e}"
            plt.close("all")
        manifest.append({"id": pid, "title": title, "file": f or "", "reason": reason})
    with open(os.path.join(args.out, "manifest.json"), "w") as fh:
        json.dump(manifest, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
