#!/usr/bin/python3
"""Plots and report.md of `dsemfem study crack-refinement` (called by the study itself).

Reads STUDY_DIR/report.json and profiles.csv; writes cod_vs_spacing.png, pareto.png,
opening_profile.png and report.md into STUDY_DIR.

    /usr/bin/python3 scripts/plot_crack_refinement.py runs/crack_refinement
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fmt(v, digits=4):
    return "—" if v is None else f"{v:.{digits}g}"


def pct(v, digits=2):
    return "—" if v is None else f"{100 * v:.{digits}f}"


def hybrid_runs(report, rule):
    return [r for r in report["runs"] if r["method"] == "hybrid" and r["rule"] == rule]


def fem_runs(report):
    return [r for r in report["runs"] if r["method"] == "fem"]


def plot_cod(out, report):
    ref = report["reference"]["cod_m"]
    lefm = report["lefm"]["cod_m"]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.6))
    for s in report["series"]:
        runs = hybrid_runs(report, s["rule"])
        L = [1e3 * r["spacing_m"] for r in runs]
        ax.plot(L, [1e6 * r["cod_m"] for r in runs], "o-", label=f"hybrid, {s['rule']} rule")
        ax2.loglog(L, [abs(r["error"]) for r in runs], "o-", label=f"hybrid, {s['rule']} rule")
    fem = fem_runs(report)
    h = [1e3 * r["fe_cell_m"] for r in fem]
    ax.plot(h, [1e6 * r["cod_m"] for r in fem], "s--", color="grey", label="FEM meshes (x = cell size)")
    ax2.loglog(h, [abs(r["error"]) for r in fem], "s--", color="grey", label="FEM meshes (x = cell size)")
    ax.axhline(1e6 * ref, color="k", lw=1.5, label="reference (extrapolated FEM)")
    ax.axhline(1e6 * lefm, color="k", ls=":", lw=1.2, label="LEFM (Tada), remote tension")
    ax.set_xscale("log")
    ax.set_xlabel("lattice spacing L [mm]")
    ax.set_ylabel(f"COD at the crack centre [µm] at {report['plate']['far_field_stress_pa'] / 1e6:g} MPa")
    ax.set_title("crack opening against resolution")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    # A first-order guide through the finest point of the main series.
    main = hybrid_runs(report, report["series"][0]["rule"])
    if main and main[-1]["error"]:
        L0, e0 = 1e3 * main[-1]["spacing_m"], abs(main[-1]["error"])
        xs = [L0, 1e3 * main[0]["spacing_m"]]
        ax2.loglog(xs, [e0 * x / L0 for x in xs], "k:", lw=1, label="slope 1")
    ax2.set_xlabel("lattice spacing L (hybrid) or FE cell size (FEM) [mm]")
    ax2.set_ylabel("|COD error| against the reference")
    ax2.set_title("error against resolution")
    ax2.legend(fontsize=8)
    ax2.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "cod_vs_spacing.png"), dpi=110)
    plt.close(fig)


def pareto_front(points):
    """Indices of the points no other point beats in both time and error."""
    front = []
    for i, (t, e) in enumerate(points):
        if not any((t2 <= t and e2 <= e) and (t2 < t or e2 < e) for j, (t2, e2) in enumerate(points) if j != i):
            front.append(i)
    return sorted(front, key=lambda i: points[i][0])


def plot_pareto(out, report):
    fig, ax = plt.subplots(figsize=(7, 5))
    everything = []
    for s in report["series"]:
        runs = hybrid_runs(report, s["rule"])
        t = [r["time_s"] for r in runs]
        e = [abs(r["error"]) for r in runs]
        ax.loglog(t, e, "o-", label=f"hybrid, {s['rule']} rule")
        for r in runs:
            ax.annotate(f"{r['layers']} layers", (r["time_s"], abs(r["error"])), fontsize=7,
                        xytext=(4, 4), textcoords="offset points")
        everything += list(zip(t, e))
    fem = fem_runs(report)[:-1]  # the finest mesh is part of the reference itself
    if fem:
        ax.loglog([r["time_s"] for r in fem], [abs(r["error"]) for r in fem], "s--", color="grey",
                  label="FEM only (coarser reference meshes)")
        everything += [(r["time_s"], abs(r["error"])) for r in fem]
    front = pareto_front(everything)
    ax.loglog([everything[i][0] for i in front], [everything[i][1] for i in front], "-", color="red", lw=3,
              alpha=0.25, label="Pareto front")
    ax.set_xlabel("wall time [s] (set-up + solve)")
    ax.set_ylabel("|COD error| against the reference")
    ax.set_title("accuracy against cost")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "pareto.png"), dpi=110)
    plt.close(fig)


def plot_profile(out, report, profiles):
    fig, ax = plt.subplots(figsize=(7, 4.6))
    n_fem = len(fem_runs(report))
    finest = n_fem - 1
    rows = [p for p in profiles if int(p["run"]) == finest]
    ax.plot([1e3 * float(p["y_m"]) for p in rows], [1e6 * float(p["opening_m"]) for p in rows], "k-", lw=2,
            label=report["runs"][finest]["label"])
    main = report["series"][0]["rule"]
    for i, r in enumerate(report["runs"]):
        if r["method"] != "hybrid" or r["rule"] != main:
            continue
        rows = [p for p in profiles if int(p["run"]) == i]
        ax.plot([1e3 * float(p["y_m"]) for p in rows], [1e6 * float(p["opening_m"]) for p in rows], "o-", ms=2.5,
                lw=1, label=r["label"])
    ax.set_xlabel("y on the crack face [mm] (tip to centre)")
    ax.set_ylabel("opening 2|u_x| [µm]")
    ax.set_title("crack opening profile")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "opening_profile.png"), dpi=110)
    plt.close(fig)


def write_markdown(out, report):
    p, h, ref, lefm = report["plate"], report["hybrid"], report["reference"], report["lefm"]
    lines = [
        "# Crack-refinement study (hybrid DSEM/FEM)",
        "",
        f"Centre-cracked plate {1e3 * p['length_m']:g} x {1e3 * p['width_m']:g} x {1e3 * p['thickness_m']:g} mm, "
        f"E = {p['young_modulus_pa'] / 1e9:g} GPa, nu = {p['poisson_ratio']:g}, crack c = "
        f"{1e3 * p['crack_length_m']:g} mm, clamped grips pulled apart; quarter model (the crack is the free part "
        "of the symmetry plane). Hybrid: a DSEM patch of "
        f"{1e3 * h['patch_depth_m']:g} mm from the crack plane and {1e3 * h['patch_margin_m']:g} mm beyond the tip, "
        f"Q{h['fe_degree']} FE cells of {1e3 * h['fe_cell_m']:g} mm elsewhere, a {h['overlap_cells']}-cell "
        f"{h['weight_profile']} overlap band, linearised lattice.",
        "",
        f"Quantity of interest: crack opening displacement (COD) at the crack centre at a far-field stress of "
        f"{p['far_field_stress_pa'] / 1e6:g} MPa.",
        "",
        f"Reference: **{1e6 * ref['cod_m']:.6g} µm** ({ref['method']}"
        + (f", order {ref['order']:.3g}" if ref["order"] is not None else "")
        + f"; the finest mesh is {pct(ref['finest_mesh_difference'], 3)} % from it). "
        f"LEFM with Tada's finite-width factor (remote tension): {1e6 * lefm['cod_m']:.6g} µm "
        f"(reference / LEFM = {ref['cod_m'] / lefm['cod_m']:.4f}).",
        "",
        "## Hybrid against resolution",
        "",
    ]
    for s in report["series"]:
        runs = hybrid_runs(report, s["rule"])
        lines += [f"### {s['rule']} rule", "",
                  "| layers | L [mm] | spheres | FE DoFs | unknowns | COD [µm] | error | set-up [s] | solve [s] | "
                  "time [s] |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for r in runs:
            lines.append(f"| {r['layers']} | {1e3 * r['spacing_m']:g} | {r['spheres']} | {r['fem_dofs']} | "
                         f"{r['unknowns']} | {1e6 * r['cod_m']:.6g} | {pct(r['error'], 3)} % | {r['setup_s']:.2f} | "
                         f"{r['solve_s']:.2f} | {r['time_s']:.2f} |")
        rr = ", ".join(fmt(x, 3) for x in s["rates_against_reference"])
        rs = ", ".join(fmt(x, 3) for x in s["rates_from_successive_differences"])
        lines += ["",
                  f"Errors {'decrease' if s['errors_decrease'] else '**do not decrease**'} with refinement. "
                  f"Observed rates (log2 of successive error ratios against the reference): {rr}; "
                  f"from successive differences (no reference): {rs or '—'}. "
                  + (f"The hybrid's own Richardson limit is {pct(s['extrapolated_error'], 3)} % from the reference."
                     if s["extrapolated_error"] is not None else ""),
                  ""]
    lines += ["## FEM reference meshes", "",
              "| cell [mm] | DoFs | COD [µm] | error against the reference | time [s] |", "|---|---|---|---|---|"]
    for r in fem_runs(report):
        lines.append(f"| {1e3 * r['fe_cell_m']:g} | {r['fem_dofs']} | {1e6 * r['cod_m']:.6g} | "
                     f"{pct(r['error'], 3)} % | {r['time_s']:.2f} |")
    lines += ["", "## Plots", "",
              "![COD and error against resolution](cod_vs_spacing.png)", "",
              "![Pareto: error against run time](pareto.png)", "",
              "![Opening profile](opening_profile.png)", "",
              f"Study time {report['elapsed_s']:.1f} s on {report['hardware_threads']} hardware threads. Data: "
              "report.json, results.csv (one row per solve), profiles.csv; the scene of every solve in scenes/; "
              "the study's parameters in parameters.prm.", ""]
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(lines))


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    out = sys.argv[1]
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    profiles = read_csv(os.path.join(out, "profiles.csv"))
    plot_cod(out, report)
    plot_pareto(out, report)
    plot_profile(out, report, profiles)
    write_markdown(out, report)


if __name__ == "__main__":
    main()
