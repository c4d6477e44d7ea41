"""The result tables of docs/results.md, computed from merged campaign files, so that they can be
regenerated and cannot drift from the campaigns they report.

    analysis/tables.py --results results/ --doc docs/results.md          # rewrite the tables in place
    analysis/tables.py --results results/ --doc docs/results.md --check  # exit 1 if any table differs

Each table in the page sits between `<!-- table: NAME -->` and `<!-- /table -->`; NAME says which
function makes it and from which campaign file (`results/<campaign>.h5`, as `scripts/run` and
`campaign merge` write them). A table whose campaign file is absent is left as it is (and named).
"""
import argparse
import os
import re
import sys

import numpy as np

from . import reader, robust



def _benchmarks(campaign):
    """The algorithms P&T is compared with, from the file's algorithm registry."""
    return next(a["compared_with"] for a in campaign["algorithms"] if a["name"] == "P&T")


def _ok(campaign):
    s = campaign["summary"]
    return s["status"] == "ok"


def _column(campaign, name, rows):
    return campaign["summary"][name][rows]


def _select(campaign, **equal):
    """Row indices of ok jobs of replication 0 whose summary columns equal the given values."""
    s = campaign["summary"]
    mask = _ok(campaign) & (s["replication"] == 0)
    for key, value in equal.items():
        col = s[key]
        mask &= np.isclose(col, value) if col.dtype.kind == "f" else (col == value)
    return np.flatnonzero(mask)


def _values(campaign, key):
    return sorted(set(campaign["summary"][key][_ok(campaign)].tolist()))


def _one(campaign, **equal):
    rows = _select(campaign, **equal)
    if len(rows) != 1:
        raise ValueError(f"expected one job with {equal}, found {len(rows)}")
    return rows[0]


def _comparison_rows(campaign, reference, benchmark, **equal):
    c = campaign["comparison"]
    mask = (c["reference"] == reference) & (c["benchmark"] == benchmark)
    for key, value in equal.items():
        mask &= np.isclose(c[key], value)
    return np.flatnonzero(mask)


def _pct(x, digits=1):
    return f"{100 * x:+.{digits}f}%"


def _range_pct(values, digits=1):
    lo, hi = min(values), max(values)
    return _pct(lo, digits) if np.isclose(lo, hi, rtol=0, atol=10 ** -(digits + 3)) else \
        f"{_pct(lo, digits)} to {_pct(hi, digits)}"


def _verdicts(campaign, rows):
    c = campaign["comparison"]
    if "verdict" not in c:
        return ""
    names, counts = np.unique(c["verdict"][rows], return_counts=True)
    return ", ".join(f"{n} {k}" for n, k in zip(names, counts))


# ---- the paper campaign ---------------------------------------------------------------------

def ee_table(campaign):
    """True ergodic EE (bit/J, 95% CI) of every algorithm versus T, one row per LIL and algorithm."""
    ts = _values(campaign, "t_s")
    head = "| LIL | algorithm | " + " | ".join(f"T = {t:g} s" for t in ts) + " |"
    lines = [head, "| --- | --- |" + " --- |" * len(ts)]
    for lil in _values(campaign, "sigma_rsi2_dbm"):
        for a in [a for a in ["P&T"] + _benchmarks(campaign) if a in _values(campaign, "algorithm")]:
            cells = []
            for t in ts:
                i = _one(campaign, algorithm=a, t_s=t, sigma_rsi2_dbm=lil)
                ee = _column(campaign, "ee_ergodic_bits_per_j", i)
                ci = reader.ee_ergodic_ci95(campaign, i)
                cells.append(f"{ee:.0f} ± {ci:.1f}")
            lines.append(f"| {lil:g} dBm | {a} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def bound_gap_table(campaign):
    """How much of the true ergodic EE the bound (9) leaves out: 1 - bound EE / true EE, over T."""
    lils = _values(campaign, "sigma_rsi2_dbm")
    lines = ["| algorithm | " + " | ".join(f"LIL {lil:g} dBm" for lil in lils) + " |",
             "| --- |" + " --- |" * len(lils)]
    for a in [a for a in ["P&T"] + _benchmarks(campaign) if a in _values(campaign, "algorithm")]:
        cells = []
        for lil in lils:
            rows = _select(campaign, algorithm=a, sigma_rsi2_dbm=lil)
            left = 1 - _column(campaign, "ee_bound_bits_per_j", rows) / _column(campaign, "ee_ergodic_bits_per_j", rows)
            cells.append(f"{100 * left.min():.1f}–{100 * left.max():.1f}%")
        lines.append(f"| {a} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _nondecreasing_in_t(campaign, algorithm, lil):
    rows = _select(campaign, algorithm=algorithm, sigma_rsi2_dbm=lil)
    order = rows[np.argsort(_column(campaign, "t_s", rows))]
    ee = _column(campaign, "ee_ergodic_bits_per_j", order)
    return bool(np.all(np.diff(ee) >= 0)), ee


def _speeds(campaign, row):
    return reader.job(campaign, campaign["summary"]["job_id"][row])["speed_mps"]


def claims_table(campaign):
    """The paper's claims (Section IV) against the paper campaign's true ergodic EE."""
    lils = _values(campaign, "sigma_rsi2_dbm")
    ts = _values(campaign, "t_s")
    low, high = min(lils), max(lils)  # LIL -80 (weak RSI) and -70 dBm (strong RSI)
    t_long = max(ts)
    rows = ["| the paper says | uavsec measures (paper campaign, true ergodic EE) | |", "| --- | --- | --- |"]

    rising = [(a, lil) for a in ["P&T"] + _benchmarks(campaign) for lil in lils if not _nondecreasing_in_t(campaign, a, lil)[0]]
    _, pt_low = _nondecreasing_in_t(campaign, "P&T", low)
    _, pt_high = _nondecreasing_in_t(campaign, "P&T", high)
    rows.append(
        f"| EE rises with T | P&T {pt_low[0]:.0f} → {pt_low[-1]:.0f} bit/J (LIL {low:g} dBm), "
        f"{pt_high[0]:.0f} → {pt_high[-1]:.0f} (LIL {high:g} dBm), T = {ts[0]:g} → {t_long:g} s; "
        + ("non-decreasing for every algorithm at both LIL values" if not rising else
           "decreasing somewhere for " + ", ".join(f"{a} at {lil:g} dBm" for a, lil in rising))
        + f" | {'holds' if not rising else 'does not hold'} |")

    # "Beats" holds where no benchmark is worse for P&T: by the comparison's verdict where the file
    # has one, else by more than the equivalence margin (1e-3 relative) in the point estimate.
    cells, beaten, ties = [], True, []
    for b in _benchmarks(campaign):
        r = _comparison_rows(campaign, "P&T", b, sigma_rsi2_dbm=low)
        gains = campaign["comparison"]["gain_rel"][r]
        if "verdict" in campaign["comparison"]:
            verdict = campaign["comparison"]["verdict"][r]
            beaten &= not bool(np.any((verdict == "worse") | (verdict == "inconclusive")))
            ties += [f"{b} at T = {t:g} s" for t, v in zip(campaign["comparison"]["t_s"][r], verdict) if v == "equivalent"]
        else:
            beaten &= bool(np.all(gains > -1e-3))
        verdicts = _verdicts(campaign, r)
        cells.append(f"over {b} {_range_pct(gains)}" + (f" ({verdicts})" if verdicts else ""))
    # A tie (equivalent within the margin) is not a win: the claim holds only where P&T is better.
    verdict_text = ("does not hold everywhere" if not beaten else
                    "holds" if not ties else "holds, except ties with " + ", ".join(ties))
    rows.append(f"| P&T beats every benchmark at LIL {low:g} dBm | " + "; ".join(cells) + " over T | "
                + verdict_text + " |")

    if "reference_own_over_best" in campaign["comparison"]:
        # The gains above use P&T with the benchmark designs as extra starts; this is what P&T's
        # own algorithm reaches without them (bound EE, best own start over the kept design).
        r = _comparison_rows(campaign, "P&T", "NJ/T", sigma_rsi2_dbm=low)
        own = campaign["comparison"]["reference_own_over_best"][r]
        won = int(np.sum(campaign["comparison"]["reference_winning_start"][r] == "own"))
        rows.append(f"| (P&T's own algorithm, LIL {low:g} dBm) | its own starts alone reach "
                    f"{own.min():.5f}–{own.max():.5f} of the kept design's bound EE (an own start won "
                    f"at {won} of {len(r)} T) | " + ("holds" if own.min() >= 0.99 else "does not hold")
                    + " |")

    r = _comparison_rows(campaign, "P&T", "NJ/T", sigma_rsi2_dbm=high)
    gains = campaign["comparison"]["gain_rel"][r]
    verdicts = _verdicts(campaign, r)
    same = bool(np.all(np.abs(gains) < 1e-3))
    rows.append(f"| P&T = NJ/T at LIL {high:g} dBm (jamming does not pay) | gain {_range_pct(gains, 3)}"
                + (f" ({verdicts})" if verdicts else "") + f" | {'holds' if same else 'does not hold'} |")

    energy = {a: _column(campaign, "energy_j_total", _one(campaign, algorithm=a, t_s=t_long, sigma_rsi2_dbm=low))
              for a in ["P&T"] + _benchmarks(campaign)}
    most = max(energy, key=energy.get)
    rows.append(f"| P/BET uses the most energy | at T = {t_long:g} s: "
                + ", ".join(f"{a} {energy[a] / 1e3:.1f} kJ" for a in ["P&T"] + _benchmarks(campaign))
                + f" | {'holds' if most == 'P/BET' else 'does not hold'} |")

    v = _speeds(campaign, _one(campaign, algorithm="NJ/T", t_s=t_long, sigma_rsi2_dbm=low))
    hovering = float(np.mean(v < 1.0))
    rows.append(f"| NJ/T \"mainly hovers\" | NJ/T at T = {t_long:g} s: median speed {np.median(v):.1f} m/s, "
                f"{100 * hovering:.0f}% of slots below 1 m/s | "
                + ("holds" if hovering > 0.5 else "does not reproduce") + " |")
    ratio = energy["NP/T"] / energy["P/BET"]
    rows.append(f"| NP/T uses about as much energy as P/BET | NP/T {energy['NP/T'] / 1e3:.1f} kJ = "
                f"{100 * ratio:.0f}% of P/BET's, {100 * energy['NP/T'] / energy['P&T']:.0f}% of P&T's | "
                + ("holds" if ratio > 0.9 else "does not reproduce") + " |")
    return "\n".join(rows)


def _comparison_grid(campaign, reference, benchmark, key, corner, head, label, cell):
    """A table of comparison rows of `reference` against `benchmark`: a column per value of the
    sweep key `key` (headed head(value), `corner` above the row labels), a row per LIL (labelled
    label(lil)), each cell cell(comparison columns, row index)."""
    c = campaign["comparison"]
    values = _values(campaign, key)
    lines = [f"| {corner} | " + " | ".join(head(v) for v in values) + " |", "| --- |" + " --- |" * len(values)]
    for lil in _values(campaign, "sigma_rsi2_dbm"):
        cells = [cell(c, _comparison_rows(campaign, reference, benchmark, **{key: v, "sigma_rsi2_dbm": lil})[0])
                 for v in values]
        lines.append(f"| {label(lil)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def own_starts_table(campaign):
    """How much of P&T comes from its own algorithm: per T and LIL, its best own start's bound EE
    over the kept design's (1 = an own start won or tied) and which kind of start won."""
    if "reference_own_over_best" not in campaign["comparison"]:
        raise ValueError("the comparison has no reference_own_over_best column (format 1 file)")
    return _comparison_grid(
        campaign, "P&T", "NJ/T", "t_s", "LIL", lambda t: f"T = {t:g} s",
        lambda lil: f"{lil:g} dBm",
        lambda c, r: f"{float(c['reference_own_over_best'][r]):.5f} ({reader.text(c['reference_winning_start'][r])})")


# ---- other campaigns ------------------------------------------------------------------------

def _gain(c, r):
    return _pct(float(c["gain_rel"][r]), 2)


def kappa_table(campaign):
    """P&T's gain over NJ/T (what jamming buys) versus the S-E path-loss exponent and LIL."""
    return _comparison_grid(campaign, "P&T", "NJ/T", "kappa", "kappa", lambda k: f"{k:g}",
                            lambda lil: f"LIL {lil:g} dBm", _gain)


def exact_table(campaign):
    """P&T-exact's gain over P&T in true ergodic EE versus T and LIL."""
    return _comparison_grid(campaign, "P&T-exact", "P&T", "t_s", "T (s)", lambda t: f"{t:g}",
                            lambda lil: f"gain over P&T, LIL {lil:g} dBm", _gain)


def acceleration_table(campaign):
    """True ergodic EE (bit/J) of every algorithm versus T and the acceleration limit, each limited
    design also relative to the same algorithm and T without a limit (a_max_mps2 = 0)."""
    limits = _values(campaign, "a_max_mps2")
    algorithms = [a for a in ["P&T"] + _benchmarks(campaign) if a in _values(campaign, "algorithm")]
    head = "| algorithm | T | " + " | ".join(
        "no limit" if a == 0 else f"a_max = {a:g} m/s²" for a in limits) + " |"
    lines = [head, "| --- | --- |" + " --- |" * len(limits)]
    for alg in algorithms:
        for t in _values(campaign, "t_s"):
            free = _column(campaign, "ee_ergodic_bits_per_j", _one(campaign, algorithm=alg, t_s=t, a_max_mps2=0))
            cells = []
            for a in limits:
                ee = _column(campaign, "ee_ergodic_bits_per_j", _one(campaign, algorithm=alg, t_s=t, a_max_mps2=a))
                cells.append(f"{ee:.0f}" if a == 0 else f"{ee:.0f} ({_pct(ee / free - 1)})")
            lines.append(f"| {alg} | {t:g} s | " + " | ".join(cells) + " |")
    return "\n".join(lines)


# The short name of each truth key (reader.TRUTH_KEYS) in a robustness table's rows.
_TRUTH_ROW_NAMES = {"truth_su_k_db": "S-U K", "truth_ue_k_db": "U-E K", "truth_se_k_db": "S-E K",
                    "truth_se_m": "S-E Nakagami m", "truth_rsi_k_db": "loop-interference K",
                    "truth_kappa": "truth_kappa", "truth_eve_radius_m": "E radius"}


def _truth_rows(campaign):
    """[(truth model label, {algorithm: truth_ee_data line}, index)] over each truth key's sweep of
    a robustness campaign (figures.truth_ee_data: the paper's model appears in each sweep)."""
    from . import figures  # the line data the robustness figures draw (needs matplotlib)

    names = {k["name"]: (_TRUTH_ROW_NAMES[k["name"]], "" if k["unit"] == "1" else " " + k["unit"])
             for k in reader.TRUTH_KEYS}
    keys = figures.truth_figure_keys(campaign)
    if not keys:
        raise ValueError("the campaign sweeps no truth key (a robustness table needs one of "
                         f"{', '.join(figures.TRUTH_FIGURE_KEYS)})")
    rows = []
    for key in keys:
        data = figures.truth_ee_data(campaign, key)  # CannotDraw is a ValueError: exit 3
        name, unit = names[key]
        held = figures.fixed_text(next(iter(data.values()))["fixed"])
        labels = {x: label for d in data.values() for x, label in zip(d["x"].tolist(), d["x_label"])}
        for x, label in sorted(labels.items()):
            # Each algorithm's index at this x (None: its job failed or is missing).
            at = {a: (d["x"].tolist().index(x) if x in d["x"].tolist() else None) for a, d in data.items()}
            text = f"{name} {label}{'' if label in ('LoS', 'Rayleigh') else unit}" + (f" ({held})" if held else "")
            rows.append((text, data, at))
    # Truth models on no key's line (a product sweep's off-axis models): a row each, named by
    # every truth key it sets.
    s = campaign["summary"]
    shown = {int(j) for _, data, _ in rows for d in data.values() for j in d["job_id"]}
    off = {}
    for i in figures._rows(campaign):  # ok jobs of replication 0, as on the lines
        if int(s["job_id"][i]) in shown:
            continue
        model = tuple(float(s[k][i]) for k in keys)
        off.setdefault(tuple(-np.inf if np.isnan(v) else v for v in model), {})[str(s["algorithm"][i])] = i
    # A truth key of one model (fixed in [truth]) is on no line: named beside each off-axis row.
    fixed = figures.fixed_text({k: float(s[k][0]) for k in campaign["sweep_keys"]
                                if k in figures.TRUTH_FIGURE_KEYS and k not in keys and not np.isnan(s[k][0])})
    for model in sorted(off):
        parts = [f"{names[k][0]} {v:g}{names[k][1]}" for k, v in zip(keys, model) if v != -np.inf]
        if fixed:
            parts[-1] += f" ({fixed})"
        data = {a: {c: np.array([v]) for c, v in figures.truth_point(campaign, i).items()}
                for a, i in off[model].items()}
        rows.append((", ".join(parts), data, {a: 0 for a in data}))
    return rows


def _robustness_algorithms(campaign):
    present = set(_values(campaign, "algorithm"))
    references = [a["name"] for a in campaign["algorithms"] if a["role"] == "reference"]
    return [a for a in references + _benchmarks(campaign) if a in present]


def _positions_below_bound(campaign, job_id):
    """E's drawn positions of a job whose exact EE falls below the design's bound EE (9); in files
    whose EEs at the positions were drawn (without eve_ee_worst_bits_per_j), by more than 5
    standard errors (as campaign compare's truth findings count them)."""
    g = campaign["file"]["jobs"][f"job-{job_id:06d}"]
    ev = g["evaluation"]
    gap = g.attrs["ee_bound_bits_per_j"] - ev["eve_ee_bits_per_j"][()]
    shared = 0.0 if "eve_ee_worst_bits_per_j" in ev.attrs else ev.attrs["ee_ergodic_stderr"]
    return int(np.count_nonzero(gap > 5.0 * shared))


def _robustness_table(campaign, cell):
    """A robustness table: a row per truth model (_truth_rows), a column per algorithm, each cell
    cell(line data, index) or a dash where the algorithm has no ok job under that model."""
    algorithms = _robustness_algorithms(campaign)
    lines = ["| truth model | " + " | ".join(algorithms) + " |", "| --- |" + " --- |" * len(algorithms)]
    for label, data, at in _truth_rows(campaign):
        cells = ["–" if at.get(a) is None else cell(data[a], at[a]) for a in algorithms]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def robustness_ee_table(campaign):
    """True EE (bit/J, 95% CI) of P&T, P&T-exact and the benchmarks per truth model of a robustness
    campaign; under an uncertain E the mean over E's positions and, in brackets, the 5% quantile
    over positions; * where bound (5) or (6) fails somewhere (finding slots > 0); † where the EE at
    some of E's positions falls below the bound EE (9)."""
    def cell(d, i):
        half = max(d["ee"][i] - d["ci_low"][i], d["ci_high"][i] - d["ee"][i])
        text = f"{d['ee'][i]:.0f} ± {half:.0f}"
        if d["eve_uncertain"][i]:
            text += f" (5%: {d['q05'][i]:.0f})"
        if d["finding_slots_u"][i] + d["finding_slots_e"][i] > 0:
            text += " *"
        if d["eve_uncertain"][i] and _positions_below_bound(campaign, int(d["job_id"][i])) > 0:
            text += " †"
        return text

    return _robustness_table(campaign, cell)


def robustness_bound_table(campaign):
    """Bound EE (9) minus the true EE (bit/J, 95% CI; > 0: the bound overstates the truth) per truth
    model and algorithm, with the finding slots of bound (5) and (6) (at E's nominal position)."""
    s = campaign["summary"]

    def cell(d, i):
        job = int(d["job_id"][i])
        ev = campaign["file"]["jobs"][f"job-{job:06d}"]["evaluation"]
        if "ee_bound_excess_bits_per_j" not in ev.attrs:  # the paper's model: a bug if it failed
            row = np.flatnonzero(s["job_id"] == job)[0]
            excess = float(s["ee_bound_bits_per_j"][row] - s["ee_ergodic_bits_per_j"][row])
            half = reader.ee_ergodic_ci95(campaign, row)
        else:
            excess = float(ev.attrs["ee_bound_excess_bits_per_j"])
            half = float(ev.attrs["ee_bound_excess_ci95"])
        slots = [len(ev[n]) if n in ev else 0 for n in ("finding_slots_u", "finding_slots_e")]
        return f"{excess:+.0f} ± {half:.0f} [{slots[0]}/{slots[1]}]"

    return _robustness_table(campaign, cell)


# ---- robust designs -------------------------------------------------------------------------

def _robust_group_text(group):
    """The table cells of a group (robust.group_of): T, then each other sweep key's value."""
    return [f"{group[0]:g}"] + ["" if v is None else f"{v:g}" for v in group[1:]]


def _robust_head(campaign):
    return ["T (s)"] + robust.other_keys(campaign)


def robust_designs_table(campaign, algorithm="P&T"):
    """One row per group (T and the other sweep keys), planning radius and E's true disc (radius > 0)
    of `algorithm` in a robust campaign (data/campaigns/robust.ini), replication 0, in bit/J: the EE
    at E's nominal position, the mean and the 5% quantile over E's positions (95% CIs in brackets)
    and E's worst position (a dense search)."""
    s = campaign["summary"]
    head = _robust_head(campaign) + ["planned for r (m)", "E in a disc of r (m)", "EE at nominal E",
                                     "mean over E", "5% quantile over E", "worst position"]
    rows = []
    for i in _select(campaign, algorithm=algorithm):
        e = campaign["file"]["jobs"][f"job-{int(s['job_id'][i]):06d}"]["evaluation"]
        if "eve_ee_worst_bits_per_j" not in e.attrs:  # E known, or positions drawn by an older uavsec
            continue
        group = robust.group_of(campaign, i)
        rows.append(((robust.group_order(group), float(s["eve_radius_m"][i]), robust.truth_radius(campaign, i)),
                     group, e.attrs))
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for (_, plan_r, truth_r), group, a in sorted(rows, key=lambda r: r[0]):
        half = a["ee_ergodic_ci95_high"] - a["ee_ergodic_bits_per_j"]

        def ci(name):
            return f"{a[name + '_bits_per_j']:.0f} [{a[name + '_ci95_low']:.0f}, {a[name + '_ci95_high']:.0f}]"

        cells = _robust_group_text(group) + [
            f"{plan_r:g}", f"{truth_r:g}", f"{a['ee_ergodic_bits_per_j']:.0f} ± {half:.0f}", ci("eve_ee_mean"),
            ci("eve_ee_q05"), f"{a['eve_ee_worst_bits_per_j']:.0f}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def robust_pairs_table(campaign):
    """Robust minus nominal design (bit/J, paired 95% CIs; uavsec_analysis.robust), replication 0,
    one row per group (T and the other sweep keys), algorithm and planning radius r > 0: at E's
    nominal position (the price), the 5% quantile over E's positions and E's worst position for each
    true disc (the gain in the tail). ValueError when nothing pairs (robust.pairs)."""
    found = {}
    for key, x, y in robust.pairs(campaign):
        if key["replication"] == 0:
            found[(key["group"], key["algorithm"], key["eve_radius_m"], key["truth_eve_radius_m"])] = (x, y)
    if not found:
        raise ValueError("no ok design planned for eve_radius_m > 0 has an ok nominal twin (eve_radius_m = 0)")
    groups = sorted({k[0] for k in found}, key=robust.group_order)
    plan_radii = sorted({k[2] for k in found})
    truth_radii = sorted({k[3] for k in found if k[3] > 0})
    head = _robust_head(campaign) + ["algorithm", "planned for r (m)", "at nominal E"]
    head += [f"5% quantile, E in {r:g} m" for r in truth_radii] + [f"worst, E in {r:g} m" for r in truth_radii]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for group in groups:
        for algorithm in _robustness_algorithms(campaign):
            for plan_r in plan_radii:
                at = {r: found.get((group, algorithm, plan_r, r)) for r in [0.0] + truth_radii}
                if not any(at.values()):
                    continue
                first = at[0.0] or next(v for v in at.values() if v)  # E known, if the campaign has it
                cells = ["{:+.0f} ± {:.1f}".format(*robust.nominal_difference(*first))]
                cells += ["–" if at[r] is None else "{:+.0f} ± {:.1f}".format(*robust.tail_difference(*at[r]))
                          for r in truth_radii]
                cells += ["–" if at[r] is None else f"{at[r][0]['worst'] - at[r][1]['worst']:+.0f}"
                          for r in truth_radii]
                lines.append("| " + " | ".join(_robust_group_text(group) + [algorithm, f"{plan_r:g}"] +
                                               cells) + " |")
    return "\n".join(lines)


# Table name -> (function, campaign file name under --results).
TABLES = {
    "paper-claims": (claims_table, "paper.h5"),
    "paper-ee": (ee_table, "paper.h5"),
    "paper-bound-gap": (bound_gap_table, "paper.h5"),
    "paper-own-starts": (own_starts_table, "paper.h5"),
    "kappa-gain": (kappa_table, "kappa.h5"),
    "exact-gain": (exact_table, "exact.h5"),
    "acceleration-ee": (acceleration_table, "acceleration.h5"),
    "robustness-ee": (robustness_ee_table, "robustness.h5"),
    "robustness-bound": (robustness_bound_table, "robustness.h5"),
    "robust-designs": (robust_designs_table, "robust.h5"),
    "robust-pairs": (robust_pairs_table, "robust.h5"),
}

MARKED = re.compile(r"(<!-- table: (?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /table -->)", re.S)


def render(text, results_dir):
    """The page's text with every marked table recomputed; also the names of tables left as they were."""
    skipped = []
    cache = {}

    def replace(match):
        name = match.group("name")
        if name not in TABLES:
            raise ValueError(f"the page names an unknown table '{name}' (known: {', '.join(TABLES)})")
        make, file = TABLES[name]
        path = os.path.join(results_dir, file)
        if not os.path.exists(path):
            skipped.append(f"{name} ({path} not found)")
            return match.group(0)
        if path not in cache:
            cache[path] = reader.read_campaign(path)
        body = make(cache[path])
        return match.group(1) + f"<!-- from {file} by analysis/tables.py -->\n" + body + "\n" + match.group(4)

    text = MARKED.sub(replace, text)
    for c in cache.values():
        c["file"].close()
    return text, skipped


def main(argv=None):
    parser = argparse.ArgumentParser(prog="tables", description=__doc__.splitlines()[0])
    parser.add_argument("--results", default="results", help="folder of merged campaign files")
    # --readme: its former name, still accepted.
    parser.add_argument("--doc", "--readme", dest="doc", default=os.path.join("docs", "results.md"),
                        help="the Markdown page whose marked tables to rewrite (default: docs/results.md)")
    parser.add_argument("--check", action="store_true", help="do not write; exit 1 if a table differs")
    args = parser.parse_args(argv)
    with open(args.doc) as f:
        old = f.read()
    try:
        new, skipped = render(old, args.results)
    except (reader.FormatError, ValueError, KeyError) as e:
        print(f"tables: error: {e}", file=sys.stderr)
        return 3
    for s in skipped:
        print(f"tables: left as is: {s}", file=sys.stderr)
    if args.check:
        if new != old:
            print(f"tables: {args.doc} differs from its campaigns; run without --check", file=sys.stderr)
            return 1
        return 0
    if new != old:
        with open(args.doc, "w") as f:
            f.write(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
