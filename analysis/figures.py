"""The data behind every figure, extracted from a merged campaign, and the plots drawn from it.

Each `*_data` function returns exactly the arrays its plot draws; the tests compare them with
the HDF5 contents. Plots are readable without the code: labelled axes with units, legends, titles
that name the scenario.
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import uavsec_reader as reader  # noqa: E402

ALGORITHMS = ["P&T", "NJ/T", "NP/T", "P/BET", "P&T-exact"]
STYLE = {"P&T": ("C0", "o"), "NJ/T": ("C1", "s"), "NP/T": ("C2", "^"), "P/BET": ("C3", "v"),
         "P&T-exact": ("C4", "D")}


def _label_axes(ax, xlabel, ylabel, title, **legend):
    """Axis labels, title, the common light grid and a legend (keyword arguments go to legend())."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(**legend)


def _rows(campaign, **equal):
    """Indices of summary rows whose columns equal the given values (status ok only)."""
    s = campaign["summary"]
    mask = s["status"] == "ok"
    for key, value in equal.items():
        mask &= np.isclose(s[key], value) if s[key].dtype.kind == "f" else (s[key] == value)
    return np.flatnonzero(mask)


def _lil_values(campaign):
    s = campaign["summary"]
    if "sigma_rsi2_dbm" in s:
        return sorted(set(s["sigma_rsi2_dbm"].tolist()))
    return [float(campaign["file"]["jobs"][f"job-{int(s['job_id'][0]):06d}"].attrs["sigma_rsi2_dbm"])]


def _t_values(campaign):
    s = campaign["summary"]
    if "t_s" in s:
        return sorted(set(s["t_s"].tolist()))
    return [float(campaign["file"]["jobs"][f"job-{int(s['job_id'][0]):06d}"].attrs["t_s"])]


def _find_job(campaign, algorithm, t_s=None, lil=None, replication=0):
    s = campaign["summary"]
    conditions = {"algorithm": algorithm, "replication": replication}
    if t_s is not None and "t_s" in s:
        conditions["t_s"] = t_s
    if lil is not None and "sigma_rsi2_dbm" in s:
        conditions["sigma_rsi2_dbm"] = lil
    rows = _rows(campaign, **conditions)
    return None if len(rows) == 0 else reader.job(campaign, s["job_id"][rows[0]])


def scenario_title(design):
    return (f"S at (0, 0), E at ({design['eve_x_m']:g}, {design['eve_y_m']:g}) m, H = {design['h_m']:g} m, "
            f"LIL {design['sigma_rsi2_dbm']:g} dBm, kappa = {design['kappa']:g}")


# ---- Fig. 2: trajectories -------------------------------------------------------------------

def trajectories_data(campaign, lil=None):
    """{algorithm: {t_s: q_m (N+1 x 2)}} for P&T, NJ/T and NP/T at the lowest LIL."""
    lil = _lil_values(campaign)[0] if lil is None else lil
    out = {}
    for a in ["P&T", "NJ/T", "NP/T"]:
        for t in _t_values(campaign):
            d = _find_job(campaign, a, t, lil)
            if d is not None:
                out.setdefault(a, {})[t] = d["q_m"]
    return out, lil


def plot_trajectories(campaign, out_dir):
    data, lil = trajectories_data(campaign, None)
    if not data:
        return []
    any_design = _find_job(campaign, next(iter(data)), None, lil)
    fig, axes = plt.subplots(1, len(data), figsize=(5 * len(data), 5.2), squeeze=False)
    for ax, (a, by_t) in zip(axes[0], data.items()):
        for t, q in sorted(by_t.items()):
            ax.plot(q[:, 0], q[:, 1], lw=1.2, label=f"T = {t:g} s")
        ax.plot(0, 0, "k^", ms=9, label="S")
        ax.plot(any_design["eve_x_m"], any_design["eve_y_m"], "rx", ms=10, mew=2, label="E")
        ax.set_aspect("equal", adjustable="datalim")
        _label_axes(ax, "x (m)", "y (m)", f"{a} trajectories", fontsize=7, loc="best")
    fig.suptitle("Fig. 2: optimized trajectories; " + scenario_title(any_design), fontsize=9)
    fig.tight_layout()
    return _save(fig, out_dir, "fig2_trajectories")


# ---- Fig. 3(a), 3(b), powers, tightness: one T, every algorithm ----------------------------

def per_slot_data(campaign, field, t_s=None, lil=None):
    """{algorithm: (time_s, values)} of a per-slot dataset at one T (default: 160 s or the largest)."""
    ts = _t_values(campaign)
    t_s = (160.0 if 160.0 in ts else ts[-1]) if t_s is None else t_s
    lil = _lil_values(campaign)[0] if lil is None else lil
    out = {}
    for a in ALGORITHMS:
        d = _find_job(campaign, a, t_s, lil)
        if d is not None:
            values = d["evaluation"][field] if field in d.get("evaluation", {}) else d[field]
            out[a] = (d["t_slot_s"], values)
    return out, t_s, lil


def plot_energy(campaign, out_dir):
    data, t_s, lil = per_slot_data(campaign, "energy_j")
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for a, (t, e) in data.items():
        ax.plot(t, e, color=STYLE[a][0], label=a, lw=1.2)
    _label_axes(ax, "time t (s)", "propulsion energy per slot (J)",
                f"Fig. 3(a): energy per slot, T = {t_s:g} s, LIL {lil:g} dBm")
    fig.tight_layout()
    return _save(fig, out_dir, "fig3a_energy", campaign)


def reference_speeds(campaign):
    """Hover (0), minimum-power and maximum-range speeds (m/s) recorded by the C++ model."""
    d = reader.job(campaign, campaign["summary"]["job_id"][0])
    return {"hover": 0.0, "minimum power": d["min_power_speed_mps"], "maximum range": d["max_range_speed_mps"]}


def plot_speed(campaign, out_dir):
    data, t_s, lil = per_slot_data(campaign, "speed_mps")
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for a, (t, v) in data.items():
        ax.plot(t, v, color=STYLE[a][0], label=a, lw=1.2)
    for (name, v), style in zip(reference_speeds(campaign).items(), [":", "--", "-."]):
        ax.axhline(v, color="gray", ls=style, lw=1, label=f"{name} speed ({v:.1f} m/s)")
    _label_axes(ax, "time t (s)", "speed (m/s)",
                f"Fig. 3(b): speed, T = {t_s:g} s, LIL {lil:g} dBm", fontsize=8)
    fig.tight_layout()
    return _save(fig, out_dir, "fig3b_speed", campaign)


def _plot_two_per_slot(campaign, out_dir, fields, ylabels, title, name, scale=1.0):
    """Two stacked per-slot panels (one field each) for every algorithm at one T."""
    panels = [per_slot_data(campaign, field) for field in fields]
    t_s, lil = panels[0][1], panels[0][2]
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for ax, (data, _, _), ylabel in zip(axes, panels, ylabels):
        for a, (t, values) in data.items():
            ax.plot(t, scale * values, color=STYLE[a][0], label=a, lw=1.1)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[1].set_xlabel("time t (s)")
    axes[0].set_title(f"{title}, T = {t_s:g} s, LIL {lil:g} dBm")
    fig.tight_layout()
    return _save(fig, out_dir, name, campaign)


def plot_powers(campaign, out_dir):
    return _plot_two_per_slot(campaign, out_dir, ["p_s_w", "p_u_w"],
                              ["source power p_S (mW)", "jamming power p_U (mW)"],
                              "Source and jamming power", "powers", scale=1e3)


def plot_tightness(campaign, out_dir):
    return _plot_two_per_slot(campaign, out_dir, ["gap_u", "gap_e"],
                              ["UAV: exact - bound (5) (bps/Hz)", "E: bound (6) - exact (bps/Hz)"],
                              "Jensen tightness per slot", "jensen_tightness")


# ---- Fig. 3(c) and gains: EE versus T ------------------------------------------------------

def ee_versus_t_data(campaign):
    """{(lil, algorithm): {'t_s', 'ee_bound', 'ee_ergodic', 'ci95'}} over T (replication 0)."""
    s = campaign["summary"]
    out = {}
    for lil in _lil_values(campaign):
        for a in ALGORITHMS:
            cond = {"algorithm": a, "replication": 0}
            if "sigma_rsi2_dbm" in s:
                cond["sigma_rsi2_dbm"] = lil
            rows = _rows(campaign, **cond)
            if len(rows) == 0:
                continue
            order = rows[np.argsort(s["t_s"][rows])] if "t_s" in s else rows
            out[(lil, a)] = {
                "t_s": s["t_s"][order] if "t_s" in s else np.array(_t_values(campaign)),
                "ee_bound": s["ee_bound_bits_per_j"][order],
                "ee_ergodic": s["ee_ergodic_bits_per_j"][order],
                "ci95": 1.96 * s["ee_ergodic_stderr"][order],
            }
    return out


def plot_ee_versus_t(campaign, out_dir):
    data = ee_versus_t_data(campaign)
    lils = sorted({k[0] for k in data})
    fig, axes = plt.subplots(1, len(lils), figsize=(6.2 * len(lils), 4.6), squeeze=False, sharey=True)
    for ax, lil in zip(axes[0], lils):
        for (l, a), d in data.items():
            if l != lil:
                continue
            color, marker = STYLE[a]
            ax.errorbar(d["t_s"], d["ee_ergodic"], yerr=d["ci95"], color=color, marker=marker, ms=4,
                        capsize=2, label=f"{a}: true ergodic EE (MC, 95% CI)")
            ax.plot(d["t_s"], d["ee_bound"], color=color, ls="--", lw=1, label=f"{a}: bound EE (9)")
        _label_axes(ax, "flight time T (s)", "energy efficiency (bit/J)",
                    f"Fig. 3(c): EE versus T, LIL {lil:g} dBm", fontsize=6.5)
    fig.tight_layout()
    return _save(fig, out_dir, "fig3c_ee_versus_t", campaign)


def gain_data(campaign, reference="P&T"):
    """{(lil, benchmark): {'t_s', 'gain', 'ci95'}} of the reference's relative gain in true EE."""
    c = campaign["comparison"]
    out = {}
    if len(c.get("point", [])) == 0:
        return out
    lil_col = c.get("sigma_rsi2_dbm")
    for i in range(len(c["point"])):
        if c["reference"][i] != reference:
            continue
        lil = float(lil_col[i]) if lil_col is not None else _lil_values(campaign)[0]
        key = (lil, c["benchmark"][i])
        d = out.setdefault(key, {"t_s": [], "gain": [], "ci95": []})
        d["t_s"].append(float(c["t_s"][i]) if "t_s" in c else _t_values(campaign)[0])
        d["gain"].append(float(c["gain_rel"][i]))
        d["ci95"].append(float(c["gain_rel_ci95"][i]))
    for d in out.values():
        order = np.argsort(d["t_s"])
        for k in ("t_s", "gain", "ci95"):
            d[k] = np.asarray(d[k])[order]
    return out


def plot_gains(campaign, out_dir, reference="P&T", name="gain_versus_t"):
    data = gain_data(campaign, reference)
    if not data:
        return []
    lils = sorted({k[0] for k in data})
    fig, axes = plt.subplots(1, len(lils), figsize=(6.2 * len(lils), 4.4), squeeze=False)
    for ax, lil in zip(axes[0], lils):
        for (l, b), d in data.items():
            if l == lil:
                ax.errorbar(d["t_s"], 100 * d["gain"], yerr=100 * d["ci95"], color=STYLE[b][0],
                            marker=STYLE[b][1], ms=4, capsize=2, label=f"over {b}")
        ax.axhline(0, color="k", lw=0.8)
        _label_axes(ax, "flight time T (s)", f"{reference} gain in true ergodic EE (%)",
                    f"{reference} gain with paired 95% CI, LIL {lil:g} dBm", fontsize=8)
    fig.tight_layout()
    return _save(fig, out_dir, name, campaign)


def _save(fig, out_dir, name, campaign=None):
    if campaign is not None:
        d = reader.job(campaign, campaign["summary"]["job_id"][0])
        fig.suptitle(f"campaign '{campaign['attrs'].get('campaign_name', '')}': " + scenario_title(d)
                     + " (LIL and T as in each panel)", fontsize=8)
        fig.tight_layout()
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for ext in ("png", "pdf"):
        path = os.path.join(out_dir, f"{name}.{ext}")
        fig.savefig(path, dpi=110)
        paths.append(path)
    plt.close(fig)
    return paths


def make_all(path, out_dir):
    campaign = reader.read_campaign(path)
    paths = []
    for plot in (plot_trajectories, plot_energy, plot_speed, plot_ee_versus_t, plot_powers, plot_tightness,
                 plot_gains):
        paths += plot(campaign, out_dir)
    if "P&T-exact" in set(campaign["summary"]["algorithm"].tolist()):
        paths += plot_gains(campaign, out_dir, reference="P&T-exact", name="exact_gain_versus_t")
    campaign["file"].close()
    return paths
