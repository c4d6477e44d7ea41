"""The data behind every figure, extracted from a merged campaign, and the plots drawn from it.

Each `*_data` function returns exactly the arrays its plot draws; the tests compare them with
the HDF5 contents. Plots are readable without the code: labelled axes with units, legends, titles
that name the scenario and every swept value.

Any sweep: each figure has one "x" key (t_s for EE versus T, time within the flight for the
per-slot plots, none for trajectories) and draws a panel (or a row) per value combination of the
campaign's other sweep keys, so that a line never joins jobs that differ in a swept value. A
figure that cannot handle the campaign raises `CannotDraw` naming the key; `make_all` then skips
it, says why, and draws the others. Only replication 0 of each point is drawn (the gains, from
the comparison table, pair every replication).
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import reader, robust  # noqa: E402

_MARKERS = "os^vDPX*"
MAX_PANELS = 6  # more panels per figure than this are unreadable; such a figure is refused
MAX_TRAJECTORY_ROWS = 4  # value combinations of Fig. 2 (each a full-path and a zoomed row)

# How a sweep key reads in a legend or panel title, and on an axis.
_KEY_TEXT = {"t_s": ("T = {} s", "flight time T (s)"),
             "a_max_mps2": ("a_max = {} m/s^2", "acceleration limit a_max (m/s^2; 0: none)"),
             "sigma_rsi2_dbm": ("LIL {} dBm", "loop-interference level sigma_RSI^2 (dBm)"),
             "kappa": ("kappa = {}", "S-E path-loss exponent kappa")}


def algorithm_style(campaign, algorithm):
    """(colour, marker) of an algorithm: by its place in the file's algorithm registry."""
    i = reader.algorithm_names(campaign).index(algorithm)
    return f"C{i % 10}", _MARKERS[i % len(_MARKERS)]


class CannotDraw(ValueError):
    """This figure cannot show this campaign faithfully (the message names the sweep key)."""


def _fmt(value):
    return f"{value:g}" if isinstance(value, (float, int, np.floating, np.integer)) else str(value)


def key_text(key, value):
    if key.startswith("truth_") and _is_nan(value):
        return f"{key} absent (the paper's model)"
    return _KEY_TEXT.get(key, (key + " = {}", key))[0].format(_fmt(value))


def combo_text(combo):
    """'LIL -80 dBm, kappa = 2' for {'sigma_rsi2_dbm': -80, 'kappa': 2}; '' for no keys."""
    return ", ".join(key_text(k, v) for k, v in combo.items())


def axis_text(key):
    return _KEY_TEXT.get(key, ("", key))[1]


def _label_axes(ax, xlabel, ylabel, title, **legend):
    """Axis labels, title, the common light grid and a legend (keyword arguments go to legend())."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(**legend)


# ---- selecting jobs by sweep values ----------------------------------------------------------

def sweep_keys(campaign, table="summary"):
    """The campaign's sweep keys; each must be a column of the table, or rows could not be told apart."""
    cols = campaign[table]
    for key in campaign["sweep_keys"]:
        if key not in cols:
            raise CannotDraw(f"sweep key '{key}' is not a column of {table}/, so its values cannot be kept apart")
    return list(campaign["sweep_keys"])


_NAN = float("nan")  # an absent truth key (the paper's model) in summary/: one object, so sets keep one


def _is_nan(value):
    return isinstance(value, float) and value != value


def _canonical(value):
    value = value.item() if hasattr(value, "item") else value
    return _NAN if _is_nan(value) else value


def _order(combo):
    """Sort key of a tuple of sweep values: an absent truth key (NaN) first."""
    return tuple((0, 0.0) if _is_nan(v) else (1, v) for v in combo)


def _mask(cols, equal):
    mask = np.ones(len(next(iter(cols.values()))), dtype=bool)
    for key, value in equal.items():
        # exact: sweep values are copied, never computed; NaN (an absent truth key) equals NaN
        mask &= np.isnan(cols[key]) if _is_nan(value) else cols[key] == value
    return mask


def _rows(campaign, **equal):
    """Indices of ok summary rows of replication 0 whose columns equal the given values."""
    s = campaign["summary"]
    mask = (s["status"] == "ok") & _mask(s, equal)
    if "replication" in s:
        mask &= s["replication"] == 0
    return np.flatnonzero(mask)


def values(campaign, key):
    """The values a sweep key takes among the ok jobs, sorted; [fixed value] for a key not swept."""
    s = campaign["summary"]
    if key in s:
        return [v for (v,) in sorted({(_canonical(v),) for v in s[key][s["status"] == "ok"].tolist()},
                                     key=_order)]
    return [_first_design(campaign)[key]]


def combinations(campaign, keys, table="summary"):
    """Every value combination of `keys` present in the table's (ok) rows, as dicts, sorted."""
    cols = campaign[table]
    if not keys:
        return [{}]
    rows = np.flatnonzero(cols["status"] == "ok") if "status" in cols else np.arange(len(cols[keys[0]]))
    combos = sorted({tuple(_canonical(cols[k][i]) for k in keys) for i in rows}, key=_order)
    return [dict(zip(keys, c)) for c in combos]


def design_keys(campaign):
    """The sweep keys other than t_s that change the designs: truth keys change only how a design is
    evaluated (each design is planned once per scenario point)."""
    return [k for k in sweep_keys(campaign) if k != "t_s" and not k.startswith("truth_")]


def design_truth(campaign):
    """The truth model whose jobs the per-design figures (trajectories, per slot) draw: the paper's
    model (every truth key absent) when the campaign has it, else the first truth model in order."""
    keys = [k for k in sweep_keys(campaign) if k.startswith("truth_")]
    return combinations(campaign, keys)[0] if keys else {}


def _panels(campaign, figure, other_keys, table="summary", limit=MAX_PANELS):
    combos = combinations(campaign, other_keys, table)
    if len(combos) > limit:
        raise CannotDraw(f"{figure}: {len(combos)} value combinations of {' x '.join(other_keys)} would need "
                         f"{len(combos)} panels (at most {limit}); plot a sub-campaign")
    return combos


def _first_design(campaign):
    """The scalar attributes (scenario, model speeds) of the first ok job, else of the first job."""
    s = campaign["summary"]
    ok = np.flatnonzero(s["status"] == "ok")
    job_id = int(s["job_id"][ok[0] if len(ok) else 0])
    return {k: reader.value(v) for k, v in campaign["file"]["jobs"][f"job-{job_id:06d}"].attrs.items()}


def _find_job(campaign, algorithm, **equal):
    rows = _rows(campaign, algorithm=algorithm, **equal)
    if len(rows) > 1:
        raise CannotDraw(f"{len(rows)} {algorithm} jobs of replication 0 have {combo_text(equal) or 'no sweep'}: "
                         "the file distinguishes them by a key it does not list in sweep_keys")
    return None if len(rows) == 0 else reader.job(campaign, campaign["summary"]["job_id"][rows[0]])


def scenario_title(design, swept=()):
    """The scenario in a line; swept keys are left out (each panel names its own values)."""
    parts = [f"S at (0, 0), E at ({design['eve_x_m']:g}, {design['eve_y_m']:g}) m, H = {design['h_m']:g} m"]
    for key in ("t_s", "sigma_rsi2_dbm", "kappa"):
        if key not in swept:
            parts.append(key_text(key, design[key]))
    return ", ".join(parts)


def _suptitle(fig, campaign, prefix=""):
    attrs = campaign["attrs"]
    warning = "; " + lost_jobs_message(campaign).split(";")[0] + ", not drawn" if lost_jobs_message(campaign) else ""
    fig.suptitle(prefix + f"campaign '{attrs.get('campaign_name', '')}': "
                 + scenario_title(_first_design(campaign), campaign["sweep_keys"]) + warning, fontsize=8)


class Output:
    """Where figures go and in which formats (a plain directory string means PNG and PDF)."""

    def __init__(self, directory, formats=("png", "pdf")):
        self.directory, self.formats = directory, tuple(formats)


def _save(fig, out, name):
    out = out if isinstance(out, Output) else Output(out)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.3 / fig.get_figheight()))  # room for the suptitle
    os.makedirs(out.directory, exist_ok=True)
    paths = []
    for ext in out.formats:
        path = os.path.join(out.directory, f"{name}.{ext}")
        fig.savefig(path, dpi=110)
        paths.append(path)
    plt.close(fig)
    return paths


# ---- Fig. 2: trajectories, full path and zoomed to S and E ----------------------------------

def trajectories_data(campaign):
    """[(combo of the sweep keys other than t_s and the truth keys, {algorithm: {t_s: q_m (N+1 x 2)}})]
    for P&T, NJ/T and NP/T: a row of panels per combination, a line per T (under a truth sweep, the
    jobs of design_truth: the designs are the same under every truth model)."""
    combos = _panels(campaign, "fig2_trajectories", design_keys(campaign), limit=MAX_TRAJECTORY_ROWS)
    truth = design_truth(campaign)
    out = []
    for combo in combos:
        by_algorithm = {}
        for a in reader.algorithm_names(campaign, trajectory_block=True):
            for t in values(campaign, "t_s"):
                d = _find_job(campaign, a, **combo, **truth,
                              **({"t_s": t} if "t_s" in campaign["summary"] else {}))
                if d is not None:
                    by_algorithm.setdefault(a, {})[t] = d["q_m"]
        if by_algorithm:
            out.append((combo, by_algorithm))
    if not out:
        raise CannotDraw("fig2_trajectories: the campaign has no ok P&T, NJ/T or NP/T job")
    return out


def zoom_box(eve_m, trajectories, radius_m=None):
    """(x_min, x_max, y_min, y_max) around S (the origin) and E: the bounding box of S, E and every
    trajectory point within radius_m of S (default 1.5 |SE|, at least 100 m), plus a 10% margin."""
    eve = np.asarray(eve_m, dtype=float)
    radius_m = max(1.5 * float(np.hypot(*eve)), 100.0) if radius_m is None else radius_m
    points = [np.zeros((1, 2)), eve.reshape(1, 2)]
    for q in trajectories:
        points.append(q[np.hypot(q[:, 0], q[:, 1]) <= radius_m])
    p = np.vstack(points)
    lo, hi = p.min(axis=0), p.max(axis=0)
    margin = 0.1 * max(hi - lo) + 10.0
    return lo[0] - margin, hi[0] + margin, lo[1] - margin, hi[1] + margin


def plot_trajectories(campaign, out_dir):
    data = trajectories_data(campaign)
    design = _first_design(campaign)
    eve = (design["eve_x_m"], design["eve_y_m"])
    columns = max(len(by_a) for _, by_a in data)
    fig, axes = plt.subplots(2 * len(data), columns, figsize=(4.6 * columns, 4.4 * 2 * len(data)), squeeze=False)
    for r, (combo, by_algorithm) in enumerate(data):
        box = zoom_box(eve, [q for by_t in by_algorithm.values() for q in by_t.values()])
        for c in range(columns):
            full, zoom = axes[2 * r][c], axes[2 * r + 1][c]
            if c >= len(by_algorithm):
                full.axis("off")
                zoom.axis("off")
                continue
            a, by_t = list(by_algorithm.items())[c]
            for ax in (full, zoom):
                for t, q in sorted(by_t.items()):
                    ax.plot(q[:, 0], q[:, 1], lw=1.2, marker="." if ax is zoom else None, ms=3,
                            label=key_text("t_s", t))
                ax.plot(0, 0, "k^", ms=9, label="S")
                ax.plot(*eve, "rx", ms=10, mew=2, label="E")
            where = f", {combo_text(combo)}" if combo else ""
            full.set_aspect("equal", adjustable="datalim")
            _label_axes(full, "x (m)", "y (m)", f"{a} trajectories{where}", fontsize=7, loc="best")
            zoom.set_xlim(box[0], box[1])
            zoom.set_ylim(box[2], box[3])
            zoom.set_aspect("equal", adjustable="datalim")
            _label_axes(zoom, "x (m)", "y (m)", f"{a} zoomed to S and E (dot: slot){where}",
                        fontsize=7, loc="best")
    _suptitle(fig, campaign, "Fig. 2: optimized trajectories; ")
    return _save(fig, out_dir, "fig2_trajectories")


# ---- Fig. 3(a), 3(b), powers, tightness: one T, every algorithm ----------------------------

def per_slot_t(campaign):
    """The T the per-slot figures show: 160 s (the paper's Fig. 3) when present, else the largest."""
    ts = values(campaign, "t_s")
    if not ts:
        raise CannotDraw("per-slot figures: the campaign has no ok job")
    return 160.0 if 160.0 in ts else ts[-1]


def per_slot_data(campaign, field, figure="per-slot figure"):
    """(T, [(combo of the sweep keys other than t_s and the truth keys, {algorithm: (time_s, values)})])
    of a per-slot dataset (of the design or its evaluation) at one T: a panel per combination, a line
    per algorithm; under a truth sweep the jobs of design_truth (an evaluation's per-slot values are
    those of that truth model)."""
    t_s = per_slot_t(campaign)
    truth = design_truth(campaign)
    out = []
    for combo in _panels(campaign, figure, design_keys(campaign)):
        lines = {}
        for a in reader.algorithm_names(campaign):
            d = _find_job(campaign, a, **combo, **truth,
                          **({"t_s": t_s} if "t_s" in campaign["summary"] else {}))
            if d is not None:
                v = d["evaluation"][field] if field in d.get("evaluation", {}) else d[field]
                t = d["t_slot_s"]
                if len(v) == len(t) + 1:  # a value per point q[0..N] (accel_mps2), not per slot
                    t = np.concatenate([[0.0], t])
                lines[a] = (t, v)
        if lines:
            out.append((combo, lines))
    if not out:
        raise CannotDraw(f"{figure}: the campaign has no ok job at {key_text('t_s', t_s)}")
    return t_s, out


def reference_speeds(campaign):
    """Hover (0), minimum-power and maximum-range speeds (m/s) recorded by the C++ model."""
    d = _first_design(campaign)
    return {"hover": 0.0, "minimum power": d["min_power_speed_mps"], "maximum range": d["max_range_speed_mps"]}


def _plot_per_slot(campaign, out_dir, fields, ylabels, title, name, scale=1.0, speeds=False, limits=False):
    """A row per field, a column per value combination of the other sweep keys, a line per algorithm."""
    panels = [per_slot_data(campaign, f, name) for f in fields]
    t_s, columns = panels[0][0], len(panels[0][1])
    fig, axes = plt.subplots(len(fields), columns, figsize=(6.4 * columns, 3.6 * len(fields) + 0.6),
                             squeeze=False, sharex=True)
    for r, ((_, data), ylabel) in enumerate(zip(panels, ylabels)):
        for c, (combo, lines) in enumerate(data):
            ax = axes[r][c]
            for a, (t, v) in lines.items():
                ax.plot(t, scale * v, color=algorithm_style(campaign, a)[0], label=a, lw=1.1)
            if speeds:
                for (label, v), style in zip(reference_speeds(campaign).items(), [":", "--", "-."]):
                    ax.axhline(v, color="gray", ls=style, lw=1, label=f"{label} speed ({v:.1f} m/s)")
            if limits and fields[r] == "accel_mps2" and combo.get("a_max_mps2", 0) > 0:
                ax.axhline(combo["a_max_mps2"], color="k", ls="--", lw=1, label="a_max")
            heading = f"{title}, {combo_text({'t_s': t_s, **combo})}" if r == 0 else ""
            _label_axes(ax, "time t (s)" if r == len(fields) - 1 else "", ylabel, heading, fontsize=7)
    _suptitle(fig, campaign)
    return _save(fig, out_dir, name)


def plot_energy(campaign, out_dir):
    return _plot_per_slot(campaign, out_dir, ["energy_j"], ["propulsion energy per slot (J)"],
                          "Fig. 3(a): energy per slot", "fig3a_energy")


def plot_speed(campaign, out_dir):
    return _plot_per_slot(campaign, out_dir, ["speed_mps"], ["speed (m/s)"], "Fig. 3(b): speed", "fig3b_speed",
                          speeds=True)


def plot_accel(campaign, out_dir):
    """Speed and acceleration versus time, a column per acceleration limit (and other sweep key)."""
    return _plot_per_slot(campaign, out_dir, ["speed_mps", "accel_mps2"],
                          ["speed (m/s)", "acceleration (m/s^2)"], "Speed and acceleration",
                          "accel_speed", limits=True)


def plot_powers(campaign, out_dir):
    return _plot_per_slot(campaign, out_dir, ["p_s_w", "p_u_w"], ["source power p_S (mW)", "jamming power p_U (mW)"],
                          "Source and jamming power", "powers", scale=1e3)


def plot_tightness(campaign, out_dir):
    return _plot_per_slot(campaign, out_dir, ["gap_u", "gap_e"],
                          ["UAV: exact - bound (5) (bps/Hz)", "E: bound (6) - exact (bps/Hz)"],
                          "Jensen tightness per slot", "jensen_tightness")


# ---- Fig. 3(c) and gains: EE and gain versus a swept key -----------------------------------

def x_key(campaign):
    """The x axis of the EE and gain figures: t_s when swept (the paper's Fig. 3(c)), else the first
    sweep key that has two values or more (a truth key fixed in [truth] is a column of one); None
    for a campaign without sweep."""
    truth = truth_figure_keys(campaign)
    keys = [k for k in sweep_keys(campaign) if not k.startswith("truth_") or k in truth]
    return "t_s" if "t_s" in keys else (keys[0] if keys else None)


def _line(cols, rows, x, figure, what, combo):
    """Rows ordered by x; refuses two rows at one x (they would differ in a key the file does not list)."""
    order = rows[np.argsort(cols[x][rows], kind="stable")]
    xs = cols[x][order]
    if len(np.unique(xs)) != len(xs):
        raise CannotDraw(f"{figure}: two {what} rows at one {x} with {combo_text(combo) or 'no other sweep key'}; "
                         "the file distinguishes them by a key it does not list in sweep_keys")
    return order


def ee_versus_data(campaign, x):
    """[(combo of the sweep keys other than x, {algorithm: {'x', 'ee_bound', 'ee_ergodic', 'ci95'}})]:
    a panel per combination, a line per algorithm over x (replication 0)."""
    figure = f"ee_versus_{x}"
    s = campaign["summary"]
    others = [k for k in sweep_keys(campaign) if k != x]
    out = []
    for combo in _panels(campaign, figure, others):
        lines = {}
        for a in reader.algorithm_names(campaign):
            rows = _rows(campaign, algorithm=a, **combo)
            if len(rows) == 0:
                continue
            order = _line(s, rows, x, figure, a, combo)
            true = [true_ee(campaign, i) for i in order]  # under an uncertain E: over E's positions
            lines[a] = {"x": s[x][order], "ee_bound": s["ee_bound_bits_per_j"][order],
                        "ee_ergodic": np.array([t[0] for t in true]),
                        "ci95": np.array([t[1] for t in true]),
                        "eve_uncertain": np.array([t[2] for t in true])}
        if lines:
            out.append((combo, lines))
    if not out:
        raise CannotDraw(f"{figure}: the campaign has no ok job")
    return out


def true_ee(campaign, i):
    """(EE, 95% CI half-width, eve_uncertain) of summary row i: the true ergodic EE or, under an
    uncertain E, the mean over E's drawn positions of the EE conditional on each
    (evaluation/eve_ee_mean_bits_per_j), as campaign compare reports it."""
    s = campaign["summary"]
    attrs = campaign["file"]["jobs"][f"job-{int(s['job_id'][i]):06d}"]["evaluation"].attrs
    if "eve_ee_mean_bits_per_j" in attrs:
        ee = float(attrs["eve_ee_mean_bits_per_j"])
        return ee, float(attrs["eve_ee_mean_ci95_high"]) - ee, True
    return float(s["ee_ergodic_bits_per_j"][i]), reader.ee_ergodic_ci95(campaign, i), False


def _figure_name(kind, x):
    return {"ee": "fig3c_ee_versus_t", "gain": "gain_versus_t"}[kind] if x == "t_s" else f"{kind}_versus_{x}"


def plot_ee_versus(campaign, out_dir, x):
    data = ee_versus_data(campaign, x)
    fig, axes = plt.subplots(1, len(data), figsize=(6.2 * len(data), 4.8), squeeze=False, sharey=True)
    for ax, (combo, lines) in zip(axes[0], data):
        for a, d in lines.items():
            color, marker = algorithm_style(campaign, a)
            what = "mean over E's positions" if d["eve_uncertain"].any() else "true ergodic EE"
            ax.errorbar(d["x"], d["ee_ergodic"], yerr=d["ci95"], color=color, marker=marker, ms=4,
                        capsize=2, label=f"{a}: {what} (MC, 95% CI)")
            ax.plot(d["x"], d["ee_bound"], color=color, ls="--", lw=1, label=f"{a}: bound EE (9)")
        heading = ("Fig. 3(c): EE versus T" if x == "t_s" else f"EE versus {x}") + (f", {combo_text(combo)}"
                                                                                   if combo else "")
        _label_axes(ax, axis_text(x), "energy efficiency (bit/J)", heading, fontsize=6.5)
    _suptitle(fig, campaign)
    return _save(fig, out_dir, _figure_name("ee", x))


def gain_data(campaign, x, reference="P&T"):
    """[(combo of the sweep keys other than x, {benchmark: {'x', 'gain', 'ci95'}})] of the
    reference's paired relative gain in true EE (comparison table): a panel per combination."""
    figure = _figure_name("gain", x) if reference == "P&T" else f"exact_{_figure_name('gain', x)}"
    c = campaign["comparison"]
    if len(c.get("point", [])) == 0:
        raise CannotDraw(f"{figure}: the comparison table is empty")
    others = [k for k in sweep_keys(campaign, "comparison") if k != x]
    out = []
    for combo in _panels(campaign, figure, others, table="comparison"):
        lines = {}
        for b in reader.algorithm_names(campaign):
            rows = np.flatnonzero((c["reference"] == reference) & (c["benchmark"] == b) & _mask(c, combo))
            if len(rows) == 0:
                continue
            order = _line(c, rows, x, figure, f"{reference} over {b}", combo)
            lines[b] = {"x": c[x][order], "gain": c["gain_rel"][order], "ci95": c["gain_rel_ci95"][order]}
        if lines:
            out.append((combo, lines))
    if not out:
        raise CannotDraw(f"{figure}: the comparison table has no row with reference {reference}")
    return out


def plot_gains(campaign, out_dir, x, reference="P&T"):
    data = gain_data(campaign, x, reference)
    fig, axes = plt.subplots(1, len(data), figsize=(6.2 * len(data), 4.6), squeeze=False)
    for ax, (combo, lines) in zip(axes[0], data):
        for b, d in lines.items():
            color, marker = algorithm_style(campaign, b)
            ax.errorbar(d["x"], 100 * d["gain"], yerr=100 * d["ci95"], color=color,
                        marker=marker, ms=4, capsize=2, label=f"over {b}")
        ax.axhline(0, color="k", lw=0.8)
        _label_axes(ax, axis_text(x), f"{reference} gain in true ergodic EE (%)",
                    f"{reference} gain with paired 95% CI" + (f", {combo_text(combo)}" if combo else ""), fontsize=8)
    _suptitle(fig, campaign)
    name = _figure_name("gain", x)
    return _save(fig, out_dir, name if reference == "P&T" else "exact_" + name)


# ---- robustness (issue 14): true EE versus a truth key, with the bound EE and its failures ----

# How the robustness figures draw each truth key (reader.TRUTH_KEYS, the registry's): the axis
# text and how the paper's model (the key absent, NaN in summary/) sits on the axis: at a value
# (0 m, the scenario's kappa), or at a position of its own with a tick label ("LoS" right of the
# largest K: K -> +inf dB is LoS). Rician K -> -inf dB is Rayleigh (left of the smallest K),
# Nakagami m = 1 is Rayleigh. A key without its text here is a KeyError on import (a test checks
# that every registered key has one).
_TRUTH_AXES = {
    "truth_su_k_db": ("S-U Rician K-factor", "LoS"),
    "truth_ue_k_db": ("U-E Rician K-factor", "LoS"),
    "truth_se_k_db": ("S-E Rician K-factor", "Rayleigh"),
    "truth_se_m": ("S-E Nakagami m", 1.0),
    "truth_rsi_k_db": ("loop-interference Rician K-factor", "Rayleigh"),
    "truth_kappa": ("S-E path-loss exponent of the world, truth_kappa", "kappa"),
    "truth_eve_radius_m": ("radius of E's position uncertainty", 0.0),
}
TRUTH_FIGURE_KEYS = {
    k["name"]: (_TRUTH_AXES[k["name"]][0] + ("" if k["unit"] == "1" else f" ({k['unit']})"),
                _TRUTH_AXES[k["name"]][1])
    for k in reader.TRUTH_KEYS
}


def truth_figure_keys(campaign):
    """The truth keys of TRUTH_FIGURE_KEYS the campaign sweeps: a column of summary/ with at least
    two models (values, or a value and the key absent); a key fixed in [truth] is a column of one."""
    s = campaign["summary"]

    def models(key):
        v = s[key].astype(float)
        return len(set(v[~np.isnan(v)].tolist())) + bool(np.isnan(v).any())

    return [k for k in TRUTH_FIGURE_KEYS if k in campaign["sweep_keys"] and models(k) >= 2]


def _absent_x(campaign, key, finite):
    """(x, tick label) of the paper's model on the axis of `key`; finite: the swept values."""
    where = TRUTH_FIGURE_KEYS[key][1]
    span = (max(finite) - min(finite)) if len(finite) > 1 else 10.0
    if where == "LoS":
        return (max(finite) if finite else 0.0) + 0.25 * span, "LoS"
    if where == "Rayleigh":
        return (min(finite) if finite else 0.0) - 0.25 * span, "Rayleigh"
    if where == "kappa":
        return float(_first_design(campaign)["kappa"]), None
    return float(where), None


TRUTH_POINT_FIELDS = ("job_id", "ee", "ci_low", "ci_high", "ee_bound", "q05", "q05_low", "q05_high",
                      "finding_slots_u", "finding_slots_e", "eve_uncertain")


def truth_point(campaign, i):
    """{TRUTH_POINT_FIELDS} of summary row i (truth_ee_data's docstring says what each is)."""
    s = campaign["summary"]
    ev = campaign["file"]["jobs"][f"job-{int(s['job_id'][i]):06d}"]["evaluation"]
    ee, half, uncertain = true_ee(campaign, i)
    q = ([float(ev.attrs[f"eve_ee_q05{n}"]) for n in ("_bits_per_j", "_ci95_low", "_ci95_high")]
         if uncertain else [np.nan] * 3)
    slots = [len(ev[n]) if n in ev else 0 for n in ("finding_slots_u", "finding_slots_e")]
    return dict(zip(TRUTH_POINT_FIELDS, (int(s["job_id"][i]), ee, ee - half, ee + half,
                                         float(s["ee_bound_bits_per_j"][i]), *q, *slots, uncertain)))


def truth_ee_data(campaign, key):
    """{algorithm: {'x', 'x_label', 'job_id', 'ee', 'ci_low', 'ci_high', 'ee_bound', 'q05', 'q05_low',
    'q05_high', 'finding_slots_u', 'finding_slots_e', 'eve_uncertain', 'fixed'}} over the truth
    models of the sweep of `key` (replication 0; compare averages every replication), ordered by
    x: the rows whose other truth keys are absent (the paper's model) where the campaign has that,
    else at their first value ('fixed': those keys and values; a product sweep, a key fixed in
    [truth]).

    'ee' is the true ergodic EE with its 95% CI; under an uncertain E (truth_eve_radius_m > 0) the
    mean over E's drawn positions of the EE conditional on each (evaluation/eve_ee_mean_bits_per_j)
    with its CI, and 'q05' the 5% quantile over positions with its CI (NaN where E is known).
    'ee_bound' is the bound EE (9) the planner optimized; 'finding_slots_u'/'_e' count the slots
    where bound (5) exceeds, (6) falls below the truth. The paper's model (key absent) is at
    _absent_x; when the sweep also has the key's paper value itself (radius 0, kappa = the
    scenario's), the explicit row is kept."""
    figure = f"ee_versus_{key}"
    s = campaign["summary"]
    if key not in s:
        raise CannotDraw(f"{figure}: the campaign does not sweep {key}")
    others = [k for k in sweep_keys(campaign) if k != key]
    keep = (s["status"] == "ok") & (s["replication"] == 0 if "replication" in s else True)
    fixed = {}  # the other truth keys' values on this line (NaN: absent, the paper's model)
    for k in others:
        if not k.startswith("truth_"):
            raise CannotDraw(f"{figure}: the campaign also sweeps {k}; plot a sub-campaign")
        v = s[k].astype(float)
        # The paper's model where the campaign has it (a union sweep), else the key's first value
        # (a product sweep, or a key fixed in [truth]).
        fixed[k] = np.nan if (len(v[keep]) == 0 or np.isnan(v[keep]).any()) else float(v[keep][0])
        keep &= np.isnan(v) if np.isnan(fixed[k]) else (v == fixed[k])
    finite = sorted({float(v) for v in s[key][keep] if not np.isnan(v)})
    absent_x, absent_label = _absent_x(campaign, key, finite)
    out = {}
    for a in reader.algorithm_names(campaign):
        rows = np.flatnonzero(keep & (s["algorithm"] == a))
        by_x = {}
        for i in rows:
            v = float(s[key][i])
            x = absent_x if np.isnan(v) else v
            if x in by_x and np.isnan(v):
                continue  # the explicit paper value (radius 0, kappa 2) already there
            by_x[x] = (i, absent_label if np.isnan(v) else None)
        if not by_x:
            continue
        cols = {c: [] for c in ("x", "x_label") + TRUTH_POINT_FIELDS}
        for x in sorted(by_x):
            i, label = by_x[x]
            cols["x"].append(x)
            cols["x_label"].append(label or _fmt(x))
            for c, v in truth_point(campaign, i).items():
                cols[c].append(v)
        out[a] = {c: (v if c == "x_label" else np.array(v)) for c, v in cols.items()}
        out[a]["fixed"] = {k: v for k, v in fixed.items() if not np.isnan(v)}
    if not out:
        held = ", ".join("absent" if np.isnan(v) else f"{k} = {v:g}" for k, v in fixed.items()) or "none"
        raise CannotDraw(f"{figure}: no ok job of the {key} sweep (other truth keys: {held})")
    return out


def fixed_text(fixed):
    """'truth_kappa = 3, ...' for the other truth keys a line holds at a value (not absent)."""
    return ", ".join(f"{k} = {v:g}" for k, v in fixed.items())


def plot_truth_ee(campaign, out_dir, key):
    """True EE versus a truth key, a line per algorithm with its 95% CI, the bound EE (9) dashed,
    the truth models where bound (5) or (6) fails circled in red; under an uncertain E the mean
    over E's positions and, dotted, the 5% quantile over positions with its CI."""
    data = truth_ee_data(campaign, key)
    fig, ax = plt.subplots(figsize=(10.4, 5.0))
    ticks = {}
    failed_labelled = False
    for a, d in data.items():
        color, marker = algorithm_style(campaign, a)
        ax.errorbar(d["x"], d["ee"], yerr=[d["ee"] - d["ci_low"], d["ci_high"] - d["ee"]], color=color,
                    marker=marker, ms=4, capsize=2, label=f"{a}: true EE (95% CI)")
        ax.plot(d["x"], d["ee_bound"], color=color, ls="--", lw=1, label=f"{a}: bound EE (9)",
                marker="_" if len(d["x"]) == 1 else None, ms=10)  # one x: a dash, not nothing
        fails = (d["finding_slots_u"] + d["finding_slots_e"]) > 0
        if fails.any():
            ax.plot(d["x"][fails], d["ee_bound"][fails], "o", mfc="none", mec="red", ms=9, mew=1.4,
                    label=None if failed_labelled else "bound (5) or (6) fails (findings > 0)")
            failed_labelled = True
        if d["eve_uncertain"].any():
            u = d["eve_uncertain"]
            ax.errorbar(d["x"][u], d["q05"][u], yerr=[d["q05"][u] - d["q05_low"][u], d["q05_high"][u] - d["q05"][u]],
                        color=color, ls=":", marker=marker, mfc="none", ms=4, capsize=2,
                        label=f"{a}: 5% quantile over E's positions (95% CI)")
        ticks.update(zip(d["x"].tolist(), d["x_label"]))
    ax.set_xticks(list(ticks), list(ticks.values()))
    title = f"True EE versus {key}" + (" (uncertain E: mean over E's positions)" if key == "truth_eve_radius_m"
                                       else "")
    held = fixed_text(next(iter(data.values()))["fixed"])
    if held:
        title += f", {held}"
    # The legend beside the axes: a line per algorithm and quantity would hide the data.
    _label_axes(ax, TRUTH_FIGURE_KEYS[key][0], "energy efficiency (bit/J)", title, fontsize=6.5,
                loc="center left", bbox_to_anchor=(1.01, 0.5))
    _suptitle(fig, campaign)
    return _save(fig, out_dir, f"ee_versus_{key}")


# ---- robust designs: robust minus nominal, paired --------------------------------------------

def robust_data(campaign):
    """{(group, algorithm): {planning radius: (true radii, diffs, 95% half-widths)}} of the robust
    minus the nominal design (replication 0, uavsec_analysis.robust; group = robust.group_of): at true
    radius 0 the EE at E's nominal position, at each true radius > 0 the 5% quantile over E's
    positions. CannotDraw when nothing pairs or the pairs have no CIs."""
    name = "robust_versus_truth_eve_radius_m"
    data = {}
    try:
        for key, x, y in robust.pairs(campaign):
            if key["replication"] != 0:
                continue
            truth_r = key["truth_eve_radius_m"]
            diff, half = robust.nominal_difference(x, y) if truth_r == 0 else robust.tail_difference(x, y)
            line = data.setdefault((key["group"], key["algorithm"]), {}).setdefault(key["eve_radius_m"], [])
            line.append((truth_r, diff, half))
    except ValueError as e:
        raise CannotDraw(f"{name}: {e}") from e
    if not data:
        raise CannotDraw(f"{name}: no ok design planned for eve_radius_m > 0 has an ok nominal twin "
                         "(eve_radius_m = 0) to pair with")
    return {k: {r: tuple(np.array(v) for v in zip(*sorted(line))) for r, line in sorted(lines.items())}
            for k, lines in data.items()}


def plot_robust(campaign, out_dir):
    """Robust minus nominal design versus the radius of E's true disc, a panel per group (T and the
    other sweep keys) and algorithm, a line per planning radius with its paired 95% CI: at 0 the price
    at E's nominal position, beyond it the gain (or loss) in the 5% quantile over E's positions."""
    data = robust_data(campaign)
    groups = sorted({g for g, _ in data}, key=robust.group_order)
    algorithms = [a for a in reader.algorithm_names(campaign) if any(a == k[1] for k in data)]
    plan_radii = sorted({r for lines in data.values() for r in lines})
    others = robust.other_keys(campaign)
    fig, axes = plt.subplots(len(groups), len(algorithms), figsize=(4.6 * len(algorithms), 3.6 * len(groups)),
                             squeeze=False, sharex=True)
    for i, group in enumerate(groups):
        title = ", ".join([f"T = {group[0]:g} s"] + [key_text(k, np.nan if v is None else v)
                                                    for k, v in zip(others, group[1:])])
        for j, a in enumerate(algorithms):
            ax = axes[i][j]
            for plan_r, (x, diff, half) in data.get((group, a), {}).items():
                k = plan_radii.index(plan_r)  # one colour per planning radius in every panel
                ax.errorbar(x, diff, yerr=half, color=f"C{k}", marker=_MARKERS[k % len(_MARKERS)], ms=4,
                            capsize=2, label=f"planned for {plan_r:g} m")
            ax.axhline(0.0, color="black", lw=0.8)
            _label_axes(ax, "E uniform in a disc of radius (m)" if i == len(groups) - 1 else "",
                        "robust - nominal (bit/J)" if j == 0 else "", f"{a}, {title}", fontsize=6.5)
    _suptitle(fig, campaign, "Robust minus nominal design, paired (at 0: E's nominal position; beyond: "
                             "5% quantile over E's positions); ")
    return _save(fig, out_dir, "robust_versus_truth_eve_radius_m")


# ---- every figure --------------------------------------------------------------------------

def figure_plan(campaign):
    """(name, draw) for every figure this campaign asks for; draw(out_dir) returns the paths or
    raises CannotDraw. EE and gain figures need a swept x key."""
    x = x_key(campaign) if campaign["sweep_keys"] else None
    plan = [("fig2_trajectories", lambda out: plot_trajectories(campaign, out)),
            ("fig3a_energy", lambda out: plot_energy(campaign, out)),
            ("fig3b_speed", lambda out: plot_speed(campaign, out))]
    if "a_max_mps2" in campaign["sweep_keys"]:
        plan.append(("accel_speed", lambda out: plot_accel(campaign, out)))
    if "eve_radius_m" in campaign["sweep_keys"]:
        plan.append(("robust_versus_truth_eve_radius_m", lambda out: plot_robust(campaign, out)))

    def refuse(name, why):
        def draw(out):
            raise CannotDraw(f"{name}: {why}")
        return draw

    keys = ", ".join(campaign["sweep_keys"]) or "none"
    # A truth sweep: each truth key's figure; the per-x EE and gain figures would join truth models
    # of different sweeps (or refuse), so the truth figures replace them.
    truth = truth_figure_keys(campaign)
    for key in truth:
        plan.append((f"ee_versus_{key}", lambda out, key=key: plot_truth_ee(campaign, out, key)))
    if x in truth:
        return plan + [("powers", lambda out: plot_powers(campaign, out)),
                       ("jensen_tightness", lambda out: plot_tightness(campaign, out))]
    if x is None:
        plan.append(("fig3c_ee_versus_t", refuse("fig3c_ee_versus_t", "the campaign sweeps no key (needs t_s)")))
    else:
        if x != "t_s":
            plan.append(("fig3c_ee_versus_t", refuse(
                "fig3c_ee_versus_t", f"the campaign does not sweep t_s (its sweep keys: {keys}); "
                f"drawing {_figure_name('ee', x)} and {_figure_name('gain', x)} instead")))
        plan.append((_figure_name("ee", x), lambda out: plot_ee_versus(campaign, out, x)))
    plan += [("powers", lambda out: plot_powers(campaign, out)),
             ("jensen_tightness", lambda out: plot_tightness(campaign, out))]
    if x is None:
        plan.append(("gain_versus_t", refuse("gain_versus_t", "the campaign sweeps no key (needs t_s)")))
    else:
        plan.append((_figure_name("gain", x), lambda out: plot_gains(campaign, out, x)))
        if "P&T-exact" in set(campaign["summary"]["algorithm"].tolist()):
            plan.append(("exact_" + _figure_name("gain", x),
                         lambda out: plot_gains(campaign, out, x, reference="P&T-exact")))
    return plan


def lost_jobs_message(campaign):
    """A warning when the campaign has failed or missing jobs (figures show the others), else None."""
    attrs = campaign["attrs"]
    not_ok = int(np.sum(campaign["summary"]["status"] != "ok"))
    lost = max(int(attrs.get("n_failed", 0)) + int(attrs.get("n_missing", 0)), not_ok)
    if lost == 0:
        return None
    return (f"{lost} of {attrs.get('n_jobs', '?')} jobs failed or are missing; every figure shows the others "
            "and says so in its title")


class UnknownFigure(ValueError):
    """--only named a figure the campaign's plan does not have."""


def make_all(path, out_dir, formats=("png", "pdf"), only=None):
    """Draws every figure the campaign allows, or those of `only` (names from its figure_plan);
    returns (paths written, messages about figures skipped and jobs not drawn)."""
    campaign = reader.read_campaign(path)
    out = Output(out_dir, formats)
    paths, messages = [], []
    try:
        plan = figure_plan(campaign)
        if only:
            names = [name for name, _ in plan]
            unknown = [n for n in only if n not in names]
            if unknown:
                raise UnknownFigure(f"--only: no figure {', '.join(unknown)} for this campaign "
                                    f"(its figures: {', '.join(names)})")
            plan = [(name, draw) for name, draw in plan if name in only]
        if lost_jobs_message(campaign):
            messages.append(lost_jobs_message(campaign))
        for name, draw in plan:
            try:
                paths += draw(out)
            except CannotDraw as e:
                plt.close("all")
                messages.append(f"skipped {e}" if str(e).startswith(name) else f"skipped {name}: {e}")
    finally:
        campaign["file"].close()
    return paths, messages


def main(argv=None):
    """make_figures RESULTS --out DIR [--only FIGURE...]. Exit 0 when at least one figure was drawn
    (each skipped figure is named on stderr with the reason; --strict makes any skip exit 2), 2 when
    none could be drawn or --only names a figure the campaign has not, 3 when the file is not a
    merged uavsec campaign."""
    parser = argparse.ArgumentParser(prog="make_figures",
                                     description="Draws the paper's figures and more from a merged campaign file.")
    parser.add_argument("results", help="merged campaign file (uavsec campaign merge)")
    parser.add_argument("--out", default="figures", help="output directory (default: figures)")
    parser.add_argument("--format", nargs="+", default=["png", "pdf"], choices=["png", "pdf", "svg"],
                        help="file formats (default: png pdf)")
    parser.add_argument("--only", nargs="+", metavar="FIGURE",
                        help="draw only these figures (names as in the output files, without extension)")
    parser.add_argument("--strict", action="store_true", help="exit 2 if any figure had to be skipped")
    args = parser.parse_args(argv)
    try:
        paths, messages = make_all(args.results, args.out, args.format, args.only)
    except reader.FormatError as e:
        print(f"make_figures: error: {e}", file=sys.stderr)
        return 3
    except UnknownFigure as e:
        print(f"make_figures: error: {e}", file=sys.stderr)
        return 2
    for m in messages:
        print(f"make_figures: {m}", file=sys.stderr)
    for p in paths:
        print(p)
    if not paths:
        print(f"make_figures: error: no figure could be drawn from {args.results}", file=sys.stderr)
        return 2
    if args.strict and any(m.startswith("skipped") for m in messages):
        print("make_figures: error: --strict and some figures were skipped", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
