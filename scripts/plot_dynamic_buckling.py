#!/usr/bin/python3
"""Plots and report.md of `dsemfem report dynamic-buckling` (called by the report itself).

Reads REPORT_DIR/report.json and each run's history (RULE/history.csv, or for runs analysed with
--existing the merged history_RULE.csv) and fields (RULE/fields.xdmf + fields.h5, or those of every
folder of an existing run); writes load_shortening.png, displacement_time.png, shapes_<rule>.png and
report.md into REPORT_DIR.

    /usr/bin/python3 scripts/plot_dynamic_buckling.py runs/dynamic_buckling
"""
import csv
import json
import os
import re
import sys

os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")
import h5py  # noqa: E402
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_history(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def smooth(t, y, window):
    if window <= 0:
        return y
    out = np.empty_like(y)
    for i, ti in enumerate(t):
        m = (t >= ti - 0.5 * window) & (t <= ti + 0.5 * window)
        out[i] = y[m].mean()
    return out


def snapshots(run_dir):
    """(time, position dataset, plastic strain dataset) of every field snapshot."""
    text = open(os.path.join(run_dir, "fields.xdmf")).read()
    out = []
    for grid in re.findall(r'<Grid Name="step_\d+".*?</Grid>', text, re.S):
        time = float(re.search(r'<Time Value="([^"]+)"', grid).group(1))
        pos = re.search(r"fields\.h5:(/step_\d+/position)", grid).group(1)
        eps = re.search(r'Name="equivalent_plastic_strain".*?fields\.h5:([^<]+)<', grid, re.S)
        out.append((time, pos, eps.group(1) if eps else None))
    return out


def run_snapshots(out, run):
    """(time, fields.h5 path, position dataset, plastic strain dataset) of a run: of its folder, or of
    every folder of a restart chain, each up to the first time of the next."""
    folders = [(s["folder"], s["first_time"]) for s in run["segments"]] if "segments" in run else [(run["folder"], 0)]
    shots = []
    for k, (folder, _) in enumerate(folders):
        end = folders[k + 1][1] if k + 1 < len(folders) else float("inf")
        directory = os.path.join(out, folder)
        shots += [(t, os.path.join(directory, "fields.h5"), pos, eps) for t, pos, eps in snapshots(directory) if t < end]
    return shots


def plot_load(out, report, histories):
    fig, ax = plt.subplots(figsize=(8, 5))
    window = report["smoothing_window_s"]
    for run in report["runs"]:
        h = histories[run["rule"]]
        s = -1e3 * h[report["end_probe"] + "_ux"]
        p = -1e-3 * h[report["load_reaction"] + "_fx"]
        line, = ax.plot(s, p, lw=0.5, alpha=0.35)
        ax.plot(s, smooth(h["time"], p, window), lw=1.5, color=line.get_color(), label=f"DSEM, {run['rule']} rule")
        ax.plot([1e3 * q["shortening"] for q in run["peaks"]], [1e-3 * q["load"] for q in run["peaks"]], "v",
                color=line.get_color(), ms=7)
    ax.axhline(1e-3 * report["squash_load"], color="k", ls="--", lw=1, label=r"squash load $\sigma_y A$")
    if "fem_buckling" in report:
        ax.axhline(1e-3 * report["fem_buckling"]["critical_load"], color="k", ls=":", lw=1.2,
                   label="FEM linear (elastic) buckling load")
    ax.set_xlabel("platen displacement (shortening) [mm]")
    ax.set_ylabel("platen load [kN]")
    ax.set_title("Load against displacement of the loading end (triangles: detected peaks)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "load_shortening.png"), dpi=130)
    plt.close(fig)


def plot_displacements(out, report, histories):
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for run in report["runs"]:
        h = histories[run["rule"]]
        t = 1e3 * h["time"]
        axes[0].plot(t, 1e3 * h[report["deflection_probe"] + "_uz"], label=f"{run['rule']} rule")
        axes[1].plot(t, -1e3 * h[report["end_probe"] + "_ux"], label=f"{run['rule']} rule")
    axes[0].set_ylabel(f"deflection w of '{report['deflection_probe']}' [mm]")
    axes[1].set_ylabel("platen shortening [mm]")
    axes[1].set_xlabel("time [ms]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "displacement_time.png"), dpi=130)
    plt.close(fig)


def plot_shapes(out, run, n_shapes=6):
    """Side views (x-z) of the deformed specimen at the snapshots spread over the run."""
    shots = run_snapshots(out, run)
    if len(shots) > n_shapes:
        pick = np.unique(np.linspace(0, len(shots) - 1, n_shapes).round().astype(int))
        shots = [shots[i] for i in pick]
    views = []
    for time, file, pos, eps in shots:
        with h5py.File(file, "r") as f:
            x = f[pos][()]
            c = f[eps][()] if eps else np.zeros(len(x))
        views.append((time, 1e3 * x[:, 0], 1e3 * x[:, 2], c))
    # A strip's side view is a long band: one per row, each with its own x range (a crushed strip
    # is a fraction of its length wide). A tube's is about as tall as long: two per row on common
    # axes, so that it is neither a narrow column nor dwarfed by white space.
    x_lo, x_hi = min(v[1].min() for v in views), max(v[1].max() for v in views)
    z_lo, z_hi = min(v[2].min() for v in views), max(v[2].max() for v in views)
    aspect = (z_hi - z_lo) / max(x_hi - x_lo, 1e-9)
    n_cols = 1 if aspect < 0.3 or len(views) == 1 else 2
    n_rows = -(-len(views) // n_cols)
    height = 1.9 if n_cols == 1 else 0.9 + 3.3 * aspect
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(8, n_rows * height), squeeze=False)
    for ax, (time, x, z, c) in zip(axes.flat, views):
        sc = ax.scatter(x, z, c=c, s=1.5 if n_cols == 1 else 0.8, cmap="viridis", vmin=0,
                        vmax=max(1e-3, float(c.max())))
        if n_cols > 1:
            ax.set_xlim(x_lo - 1, x_hi + 1)
            ax.set_ylim(z_lo - 1, z_hi + 1)
        ax.set_aspect("equal")
        ax.set_ylabel("z [mm]")
        ax.set_title(f"t = {1e3 * time:.3f} ms", fontsize=8, loc="left")
        # pad: room for half the last x tick label (it was clipped by the bar).
        fig.colorbar(sc, ax=ax, fraction=0.03 if n_cols == 1 else 0.04, pad=0.02 if n_cols == 1 else 0.05,
                     label="eq. plastic strain")
    for ax in list(axes.flat)[len(views):]:
        ax.set_visible(False)
    for column in range(n_cols):  # under each column's lowest view (the last row may be short)
        axes[(len(views) - 1 - column) // n_cols, column].set_xlabel("x [mm]")
    fig.suptitle(f"Deformed shapes, side view, {run['rule']} rule", fontsize=10)
    fig.tight_layout()
    name = f"shapes_{run['rule']}.png"
    fig.savefig(os.path.join(out, name), dpi=130)
    plt.close(fig)
    return name, [s[0] for s in shots]


def main(out):
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    histories = {r["rule"]: read_history(os.path.join(out, r.get("history", os.path.join(r["folder"], "history.csv"))))
                 for r in report["runs"]}
    plot_load(out, report, histories)
    plot_displacements(out, report, histories)
    shapes = [plot_shapes(out, r) for r in report["runs"]]

    squash = report["squash_load"]
    fem = report.get("fem_buckling", {}).get("critical_load")
    lines = ["# Dynamic buckling (DSEM)", "",
             f"Scene: `{report['scene']}` — {report['title']}.", "",
             f"Squash load σ_y A = {squash / 1e3:.2f} kN (σ_y = {report['yield_stress'] / 1e6:.0f} MPa, "
             f"A = {1e6 * report['cross_section_area']:.1f} mm²)."]
    if fem:
        lines.append(f"FEM linear (elastic) buckling load of the same specimen (no imperfection): {fem / 1e3:.2f} kN "
                     f"(`fem_buckling/`, factors {', '.join(f'{x:.4g}' for x in report['fem_buckling']['factors'])}).")
    lines += ["", f"Load = platen reaction, smoothed by a centred moving average over "
              f"{1e6 * report['smoothing_window_s']:.0f} µs; a peak counts once the smoothed load has fallen by "
              f"{100 * report['peak_drop_fraction']:.0f}% of the run's largest smoothed load after it.", "",
              "| rule | spheres | steps | run time [s] | first peak [kN] | / squash | / FEM buckling | peaks | "
              "decreasing | max contacts | max overlap / r | energy balance |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in report["runs"]:
        first = r.get("first_peak_load")
        lines.append(
            f"| {r['rule']} | {r['spheres']} | {r['steps']:.0f} | "
            + (f"{r['wall_s']:.0f}" if r.get("wall_s_complete", True)
               else f"≥ {r['wall_s']:.0f}" if r["wall_s"] > 0 else "not known") + " | "
            + (f"{first / 1e3:.2f} | {first / squash:.3f} | " if first else "— | — | ")
            + (f"{first / fem:.3f}" if first and fem else "—")
            + f" | {r['n_peaks']} | {('yes' if r['peaks_decreasing'] else 'no') if r['n_peaks'] >= 2 else '—'} | "
            f"{r['max_contacts']:.0f} | "
            f"{r['max_overlap_over_radius']:.4f} | {r['balance_error_max']:.1e} |")
    for r in report["runs"]:
        if "segments" in r:
            lines += ["", f"The {r['rule']} run was analysed from {len(r['segments'])} run folder(s), each continued "
                      "from a checkpoint of the one before (`dsemfem run --restart`):", "",
                      "| folder | first time [ms] | last time [ms] | run time [s] |", "|---|---|---|---|"]
            for g in r["segments"]:
                wall = "stopped (not known)" if g["wall_s"] is None else f"{g['wall_s']:.0f}"
                lines.append(f"| `{g['folder']}` | {1e3 * g['first_time']:.3f} | {1e3 * g['last_time']:.3f} | {wall} |")
        if not r.get("last_folder_completed", True):
            why = (f" (it failed: {r['last_folder_failure']})" if "last_folder_failure" in r
                   else " (no summary.json: stopped by hand, or still running)")
            lines += ["", f"**The {r['rule']} run's last folder did not reach its end time{why}: this analysis "
                      f"ends at t = {1e3 * r['stopped_at_time']:.3f} ms**, its run time and speed are not known."]
        if r["history_rows_with_contact"]:
            lines += ["", f"{r['rule']}: contact in {r['history_rows_with_contact']} of {r['history_rows']} history "
                      f"rows from t = {1e3 * r['first_contact_time']:.3f} ms, at most {r['max_contacts']:.0f} pairs, "
                      f"largest overlap {100 * r['max_overlap_over_radius']:.2f}% of r."]
    lines += ["", "## Peaks", "", "Contact pairs and overlap: the largest over the history rows within the smoothing "
              "window around the peak.", "",
              "| rule | peak | time [ms] | shortening [mm] | load [kN] | unsmoothed max [kN] | contact pairs | "
              "overlap / r |", "|---|---|---|---|---|---|---|---|"]
    for r in report["runs"]:
        for k, q in enumerate(r["peaks"]):
            lines.append(f"| {r['rule']} | {k + 1} | {1e3 * q['time']:.3f} | {1e3 * q['shortening']:.3f} | "
                         f"{q['load'] / 1e3:.2f} | {q['raw_load'] / 1e3:.2f} | {q.get('contacts', 0):.0f} | "
                         f"{q.get('overlap_over_radius', 0):.4f} |")
    for r in report["runs"]:
        if "n_peaks_with_contact" in r:
            lines += ["", f"{r['rule']}: {r['n_peaks_with_contact']} of {r['n_peaks']} peaks carried with self-contact "
                      f"active; decreasing among them: {'yes' if r['peaks_with_contact_decreasing'] else 'no'} "
                      "(at least two needed)."]
    lines += ["", "![load against shortening](load_shortening.png)", "",
              "![deflection and shortening against time](displacement_time.png)", ""]
    for name, times in shapes:
        lines += [f"![deformed shapes]({name})", ""]
    lines += [f"Report time {report['elapsed_s']:.0f} s. Numbers: report.json, peaks.csv; fields: "
              + ", ".join(f"`{os.path.join(r['folder'], 'fields.xdmf')}`" for r in report["runs"]) + " (ParaView)."]
    with open(os.path.join(out, "report.md.tmp"), "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(os.path.join(out, "report.md.tmp"), os.path.join(out, "report.md"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_dynamic_buckling.py REPORT_DIR")
    main(sys.argv[1])
