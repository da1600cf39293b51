#!/usr/bin/python3
"""Plots and report.md of `dsemfem report plate-bending` (called by the report itself).

Reads REPORT_DIR/report.json, profiles.csv and plastic_columns.csv; writes profiles_<p>MPa.png,
error_vs_time.png, plastic_zones_<p>MPa.png, fem_convergence.png and report.md into REPORT_DIR.

    /usr/bin/python3 scripts/plot_plate_bending.py runs/plate_bending
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

RASTER = 240  # pixels per side, as PlateComparison in the C++ report


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def pct(v, digits=2):
    return "—" if v is None else f"{100 * v:.{digits}f}"


def fmt(v, digits=3):
    return "—" if v is None else f"{v:.{digits}g}"


def run_label(run):
    if run["method"] == "fem":
        return run["description"]
    if run["method"] == "hybrid":
        return f"hybrid ({run['layers']}-layer patch + FEM {run['mesh']})"
    return f"{run['variant']} ({run['layers']} layers)"


def plot_profiles(out, report, profiles, runs, shown, load):
    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5), squeeze=False)
    ref = len([r for r in runs if r["method"] == "fem"]) - 1
    for li, line in enumerate(["I", "II"]):
        rows = [p for p in profiles if int(p["run"]) == ref and p["line"] == line and float(p["load_mpa"]) == load]
        coord = "x" if line == "I" else "y"
        for c, comp in enumerate(["ux", "uy", "uz"]):
            ax = axes[li][c]
            s = [1e3 * float(p[coord]) for p in rows]
            ax.plot(s, [1e6 * float(p[comp]) for p in rows], "k-", lw=2.2, label="FEM " + runs[ref]["mesh"] + " (reference)")
            for i in shown:
                pr = [p for p in profiles if int(p["run"]) == i and p["line"] == line and float(p["load_mpa"]) == load]
                if not pr:
                    continue
                ax.plot([1e3 * float(p[coord]) for p in pr], [1e6 * float(p[comp]) for p in pr], "o-", ms=2.5, lw=1,
                        label=run_label(runs[i]))
            ax.set_title(f"line {line} ({'y = a/2' if line == 'I' else 'x = a/4'}), {comp}")
            ax.set_xlabel(f"{coord} [mm]")
            ax.set_ylabel(f"{comp} [µm]")
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"Top-surface displacements at p = {load:g} MPa")
    fig.tight_layout()
    name = f"profiles_{load:g}MPa.png"
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)
    return name


def worst_displacement(entry):
    vals = [entry[k] for k in ("err_ux", "err_uy", "err_uz") if entry[k] is not None]
    return max(vals) if vals else None


def load_entry(run, load):
    return next((l for l in run["loads"] if l["load_mpa"] == load), None)


def plot_error_vs_time(out, runs, loads):
    """One row per comparison load: displacement error (max of ux, uy, uz over both lines) and
    shear-resultant error against run time, for the FEM h-refinement and every DSEM variant."""
    fig, axes = plt.subplots(len(loads), 2, figsize=(13, 4.2 * len(loads)), squeeze=False)
    ref = [i for i, r in enumerate(runs) if r["method"] == "fem"][-1]
    for row, load in enumerate(loads):
        for ax, metric, title in ((axes[row][0], lambda l: worst_displacement(l), "displacement (max of ux, uy, uz)"),
                                  (axes[row][1], lambda l: l["err_force"], "shear resultant on x = a/4")):
            fem = [r for i, r in enumerate(runs) if r["method"] == "fem" and i != ref and load_entry(r, load)]
            if fem:
                ys = [100 * max(metric(load_entry(r, load)) or 0, 1e-4) for r in fem]
                ax.plot([r["time_s"] for r in fem], ys, "ks-", label="FEM h-refinement")
                for r, y in zip(fem, ys):
                    ax.annotate(r["mesh"], (r["time_s"], y), fontsize=7)
            series = {}
            for r in runs:
                l = load_entry(r, load) if r["method"] in ("dsem", "hybrid") else None
                if l and metric(l) is not None:
                    series.setdefault(r["variant"], []).append((r, metric(l)))
            for name, rs in series.items():
                rs.sort(key=lambda x: x[0]["layers"])
                hybrid = rs[0][0]["method"] == "hybrid"
                ax.plot([r["time_s"] for r, _ in rs], [100 * max(v, 1e-4) for _, v in rs],
                        "D" if hybrid else ("o-" if len(rs) > 1 else "o"), ms=8 if hybrid else 6,
                        label="hybrid: DSEM patch + FEM" if hybrid else "DSEM " + name)
                if len(rs) > 1:
                    for r, v in rs:
                        ax.annotate(f"{r['layers']} layers", (r["time_s"], 100 * max(v, 1e-4)), fontsize=7)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("run time [s] (set-up + solve)")
            ax.set_ylabel("error against the FEM reference [%]")
            ax.set_title(f"{title}, p = {load:g} MPa", fontsize=10)
            ax.grid(alpha=0.3, which="both")
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"Error against run time (reference: {runs[ref]['description']})")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "error_vs_time.png"), dpi=100)
    plt.close(fig)
    return "error_vs_time.png"


def raster(columns, plate):
    a, b = plate[0], plate[1]
    img = np.zeros((RASTER, RASTER))
    xs = (np.arange(RASTER) + 0.5) * a / RASTER
    ys = (np.arange(RASTER) + 0.5) * b / RASTER
    for c in columns:
        x, y, dx, dy, e = (float(c[k]) for k in ("x", "y", "dx", "dy", "plastic_strain"))
        ix = (xs >= x - dx / 2 - 1e-12) & (xs <= x + dx / 2 + 1e-12)
        iy = (ys >= y - dy / 2 - 1e-12) & (ys <= y + dy / 2 + 1e-12)
        img[np.ix_(iy, ix)] = np.maximum(img[np.ix_(iy, ix)], e)
    return img


def plot_plastic(out, report, plastic, runs, shown, load):
    ref = [i for i, r in enumerate(runs) if r["method"] == "fem"][-1]
    panels = [ref] + shown
    fig, axes = plt.subplots(1, len(panels), figsize=(3.6 * len(panels), 3.8), squeeze=False)
    plate = report["plate_m"]
    imgs = []
    for i in panels:
        cols = [c for c in plastic if int(c["run"]) == i and float(c["load_mpa"]) == load]
        imgs.append(raster(cols, plate))
    vmax = max([img.max() for img in imgs] + [1e-12])
    for ax, i, img in zip(axes[0], panels, imgs):
        im = ax.imshow(np.where(img > 0, img, np.nan), origin="lower", extent=[0, 1e3 * plate[0], 0, 1e3 * plate[1]],
                       vmin=0, vmax=vmax, cmap="inferno_r")
        if img.max() > 0:
            ax.contour(np.linspace(0, 1e3 * plate[0], RASTER), np.linspace(0, 1e3 * plate[1], RASTER),
                       (img > 0).astype(float), levels=[0.5], colors="k", linewidths=0.6)
        title = run_label(runs[i])
        if i != ref:
            ov = next((l["plastic_overlap"] for l in runs[i]["loads"] if l["load_mpa"] == load), None)
            title += f"\noverlap {fmt(ov, 2)}"
        ax.set_title(title, fontsize=8)
        ax.set_xlabel("x [mm]")
    axes[0][0].set_ylabel("y [mm]")
    fig.colorbar(im, ax=list(axes[0]), shrink=0.8, label="max equivalent plastic strain in the column")
    fig.suptitle(f"Plastic zones seen from above, p = {load:g} MPa")
    name = f"plastic_zones_{load:g}MPa.png"
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)
    return name


def plot_convergence(out, report, runs):
    steps = report["fem_convergence"]["steps"]
    if not steps:
        return None
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for load in report["loads_mpa"]:
        xs, ys = [], []
        for s in steps:
            l = next((l for l in s["loads"] if l["load_mpa"] == load), None)
            if l:
                vals = [l[k] for k in ("change_ux", "change_uy", "change_uz", "change_force") if l[k] is not None]
                xs.append(s["dofs"])
                ys.append(100 * max(max(vals), 1e-7))
        ax.loglog(xs, ys, "o-", label=f"{load:g} MPa")
    ax.axhline(100 * report["fem_convergence"]["target"], color="k", ls="--", lw=0.8, label="0.1 % target")
    ax.set_xlabel("FEM DoFs")
    ax.set_ylabel("largest change from the previous mesh [%]")
    ax.set_title("FEM reference convergence (Q2)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fem_convergence.png"), dpi=110)
    plt.close(fig)
    return "fem_convergence.png"


def main(out):
    report = json.load(open(os.path.join(out, "report.json")))
    profiles = read_csv(os.path.join(out, "profiles.csv"))
    plastic = read_csv(os.path.join(out, "plastic_columns.csv"))
    runs = report["runs"]
    dsem = [i for i, r in enumerate(runs) if r["method"] == "dsem"]
    best = report["best_variant"]["run"] if report["best_variant"] else None
    first_layers = min((runs[i]["layers"] for i in dsem), default=None)
    # Profiles: the 3-layer variants of the matrix that completed, plus the best rule refined.
    shown = [i for i in dsem if runs[i]["completed"] and runs[i]["layers"] == first_layers
             and runs[i]["variant"] in ("uniform-filled", "seed-filled", "cell-centres", "calibrated")]
    shown += [i for i in dsem if runs[i]["variant"] == "calibrated" and runs[i]["layers"] != first_layers]
    plastic_shown = [i for i in dsem if runs[i]["completed"] and runs[i]["layers"] == first_layers
                     and runs[i]["variant"] in ("uniform-filled", "calibrated", "calibrated-spring")]
    hybrid = [i for i, r in enumerate(runs) if r["method"] == "hybrid" and r["completed"]]
    shown += hybrid
    plastic_shown += hybrid

    figures = {}
    for load in report["loads_mpa"]:
        figures[("profiles", load)] = plot_profiles(out, report, profiles, runs, shown, load)
        figures[("plastic", load)] = plot_plastic(out, report, plastic, runs, plastic_shown, load)
    time_plot = plot_error_vs_time(out, runs, report["loads_mpa"])
    conv_plot = plot_convergence(out, report, runs)

    ref = [r for r in runs if r["method"] == "fem"][-1]
    md = []
    md.append("# Plate-bending validation: DSEM against FEM\n")
    a, b, t = report["plate_m"]
    md.append(f"Clamped square plate {1e3*a:g} × {1e3*b:g} × {1e3*t:g} mm under uniform pressure, compared at "
              f"{', '.join(f'{l:g}' for l in report['loads_mpa'])} MPa (scene `{os.path.basename(report['scene'])}`"
              + (f", overrides {report['overrides']}" if report["overrides"] else "") + "). "
              "Benchmark and measures: docs/validation.md. Errors are fractions of the FEM reference, in per cent: "
              "displacements max |Δu| / max |u_FEM| along lines I (y = a/2) and II (x = a/4) on the top surface, the "
              "worse line; force: the transverse shear resultant on x = a/4; plastic overlap: |A∩B| / |A∪B| of the "
              "plastic zones seen from above (1 = identical).\n")
    md.append(f"**Reference:** {ref['description']}, {ref['unknowns']} DoFs. ")
    conv = report["fem_convergence"]
    if conv["steps"]:
        last = conv["steps"][-1]["largest_change"]
        md.append(f"Mesh convergence: the largest change of any compared quantity from the previous mesh is "
                  f"{pct(last, 3)} % ({'below' if conv['converged'] else 'not yet below'} the 0.1 % target).\n")
    else:
        md.append("Only one FEM mesh was run (no convergence check at this size).\n")
    if report["best_variant"]:
        bv = runs[best]
        md.append(f"**Best {bv['layers']}-layer variant:** `{bv['variant']}` — worst error over loads: ux {pct(bv['err_ux'])} %, "
                  f"uy {pct(bv['err_uy'])} %, uz {pct(bv['err_uz'])} %, force {pct(bv['err_force'])} % "
                  f"(goal: ≤ 2 % each displacement component, ≤ 1 % force).\n")

    md.append("## Every run (worst over the loads)\n")
    md.append("| run | layers / mesh | unknowns | time [s] | err ux % | err uy % | err uz % | err force % | err reaction % | plastic overlap (min) | status |")
    md.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in runs:
        size = r["mesh"] if r["method"] == "fem" else str(r["layers"])
        status = "ok" if r["completed"] else "failed: " + r.get("failure", "").replace("|", "/")[:160]
        md.append(f"| {r['variant']} | {size} | {r['unknowns']} | {r['time_s']:.1f} | {pct(r['err_ux'])} | {pct(r['err_uy'])} | "
                  f"{pct(r['err_uz'])} | {pct(r['err_force'])} | {pct(r['err_reaction'], 4)} | {fmt(r['plastic_overlap'], 2)} | {status} |")
    md.append("")
    md.append("## Per load\n")
    md.append("| run | layers | load MPa | err ux % | err uy % | err uz % | err force % | Q(a/4) N | plastic overlap | plastic area mm² (ref) | max plastic strain |")
    md.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in runs:
        for l in r["loads"]:
            md.append(f"| {r['variant']} | {r['layers'] if r['layers'] is not None else r['mesh']} | {l['load_mpa']:g} | "
                      f"{pct(l['err_ux'])} | {pct(l['err_uy'])} | {pct(l['err_uz'])} | {pct(l['err_force'])} | "
                      f"{l['section_shear_n']:.1f} | {fmt(l['plastic_overlap'], 2)} | "
                      f"{1e6*l['plastic_area_m2']:.0f} ({1e6*l['reference_plastic_area_m2']:.0f}) | {fmt(l['max_plastic_strain'])} |")
    md.append("")
    if conv["steps"]:
        md.append("## FEM reference convergence\n")
        md.append("| mesh | from | DoFs | time [s] | load MPa | Δux % | Δuy % | Δuz % | Δforce % |")
        md.append("|---|---|---|---|---|---|---|---|---|")
        for s in conv["steps"]:
            for l in s["loads"]:
                md.append(f"| {s['mesh']} | {s['previous']} | {s['dofs']} | {s['time_s']:.1f} | {l['load_mpa']:g} | "
                          f"{pct(l['change_ux'], 3)} | {pct(l['change_uy'], 3)} | {pct(l['change_uz'], 3)} | {pct(l['change_force'], 3)} |")
        md.append("")
        if conv_plot:
            md.append(f"![FEM convergence]({conv_plot})\n")
    md.append("## Error against run time\n")
    md.append(f"![error against run time]({time_plot})\n")
    md.append("## Line profiles\n")
    for load in report["loads_mpa"]:
        md.append(f"![profiles at {load:g} MPa]({figures[('profiles', load)]})\n")
    md.append("## Plastic zones\n")
    for load in report["loads_mpa"]:
        md.append(f"![plastic zones at {load:g} MPa]({figures[('plastic', load)]})\n")
    md.append("## Files\n")
    md.append("report.json (every run and number), runs.csv, profiles.csv (DSEM and FEM at the same points), "
              "plastic_columns.csv, fem_convergence.csv, fields/*.xdmf (FEM meshes and the calibrated DSEM runs; "
              "open in ParaView), log.txt, scene.prm (the resolved scene).\n")
    with open(os.path.join(out, "report.md.tmp"), "w") as f:
        f.write("\n".join(md))
    os.replace(os.path.join(out, "report.md.tmp"), os.path.join(out, "report.md"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
