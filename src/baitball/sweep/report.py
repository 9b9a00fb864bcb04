"""Aggregate a sweep's table: means and 95% confidence intervals against each swept key.

Per run: kill ratio ``killed / n_prey``, escape ratio ``escaped / n_prey``, time to
resolution ``t_end`` of the runs that resolved before ``t_max`` (the others are
censored and left out; their share is the resolved ratio). Over a group of runs:

* a mean with the Student-t interval ``x̄ ± t(0.975, n-1) s / sqrt(n)``;
* attacks per kill as the ratio of totals ``R = Σ attacks / Σ killed`` (runs without a
  kill still count their attacks), with the delta-method interval
  ``R ± t(0.975, n-1) s_z / (sqrt(n) k̄)``, ``z_i = attacks_i - R killed_i``.

Grid keys group by value; a random key groups by value when it takes few values,
otherwise by quantile bins of its drawn values. Every group marginalises over the other
keys. An interval needs two runs (NaN otherwise).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import printable

#: (column, label) of each reported figure, in the order of the table.
METRICS = (
    ("kill_ratio", "kill ratio"),
    ("escape_ratio", "escape ratio"),
    ("time_to_resolution", "time to resolution [s]"),
    ("attacks_per_kill", "attacks per kill"),
    ("resolved_ratio", "resolved ratio"),
    # the story of the hunt (summary.json's "story", metrics.Monitor)
    ("story.ring_gap_deg", "ring gap at attack [deg]"),
    ("story.ring_closed_share", "attacks from a closed ring"),
    ("story.first_attack_open_water", "first attack in open water"),
    ("story.escapes_west_share", "escapes west"),
    ("story.trap_time", "trap [pred-s]"),
    ("story.rechase_time", "re-chase [pred-s]"),
    ("story.ring_before_food", "ring before the school at the food"),
    ("story.full_cycle", "full cycle"),
    ("story.both_fates", "both fates"),
    ("story.kill_before_attack", "kill before the first attack"),
)
ALL = "(all)"


def t_quantile(n: int, level: float = 0.95) -> float:
    """The two-sided Student-t quantile for ``n`` samples (NaN below two)."""
    if n < 2:
        return float("nan")
    from scipy.stats import t

    return float(t.ppf(0.5 + level / 2, n - 1))


def mean_ci(x, level: float = 0.95) -> tuple[float, float, float, int]:
    """Mean, interval low and high, and the number of finite samples of ``x``."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    n = x.size
    if n == 0:
        return (float("nan"),) * 3 + (0,)
    m = float(x.mean())
    if n < 2:
        return m, float("nan"), float("nan"), n
    h = t_quantile(n, level) * float(x.std(ddof=1)) / math.sqrt(n)
    return m, m - h, m + h, n


def ratio_ci(a, k, level: float = 0.95) -> tuple[float, float, float, int]:
    """``Σa / Σk`` with its delta-method interval (NaN when ``Σk == 0``)."""
    a, k = np.asarray(a, dtype=float), np.asarray(k, dtype=float)
    n = a.size
    if n == 0 or k.sum() == 0:
        return (float("nan"),) * 3 + (n,)
    r = float(a.sum() / k.sum())
    if n < 2:
        return r, float("nan"), float("nan"), n
    z = a - r * k
    h = t_quantile(n, level) * float(z.std(ddof=1)) / (math.sqrt(n) * float(k.mean()))
    return r, r - h, r + h, n


def per_run(df):
    """The per-run figures the report aggregates, as columns of a copy of ``df``."""
    out = df.copy()
    n = out["n_prey"].astype(float)
    out["kill_ratio"] = out["killed"] / n
    out["escape_ratio"] = out["escaped"] / n
    resolved = out["end_reason"] == "resolved"
    out["resolved_ratio"] = resolved.astype(float)
    out["time_to_resolution"] = out["t_end"].where(resolved, np.nan)
    return out


def group_stats(g) -> dict[str, Any]:
    """Every figure of METRICS (mean, lo, hi, n) over one group of runs."""
    row: dict[str, Any] = {"n": int(len(g))}
    for col, _ in METRICS:
        if col == "attacks_per_kill":
            m, lo, hi, n = ratio_ci(g["attacks"], g["killed"])
        elif col not in g:  # a table from before the figure existed
            m, lo, hi, n = (float("nan"),) * 3 + (0,)
        else:
            m, lo, hi, n = mean_ci(g[col])
        row.update({col: m, f"{col}_lo": lo, f"{col}_hi": hi, f"{col}_n": n})
    return row


def _label(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return str(v)


@dataclass
class Group:
    key: str
    label: str
    x: Any           # value, or the mean of a bin's values
    mask: Any


def groups(df, key: str, manifest: dict[str, Any], bins: int = 5) -> list[Group]:
    """The groups of runs of one swept key, in the order of its values."""
    import pandas as pd

    col = df[key]
    labels = col.map(_label)
    random = key in manifest.get("random_keys", [])
    numeric = pd.api.types.is_numeric_dtype(col) and not pd.api.types.is_bool_dtype(col)
    distinct = labels.unique()
    if random and numeric and len(distinct) > bins:
        points = np.unique(col.to_numpy(dtype=float))
        edges = np.quantile(points, np.linspace(0, 1, bins + 1))
        idx = np.clip(np.searchsorted(edges, col.to_numpy(dtype=float), side="right") - 1,
                      0, bins - 1)
        out = []
        for b in range(bins):
            mask = idx == b
            if mask.any():
                lo, hi = edges[b], edges[b + 1]
                out.append(Group(key, f"[{lo:.4g}, {hi:.4g}]", float(col[mask].mean()), mask))
        return out
    if not random:  # grid order, as written
        values = [_label(v) for v in _grid_values(manifest, key)]
    else:
        values = sorted(distinct, key=lambda s: (_num(s) is None, _num(s) or 0, s))
    return [Group(key, v, col[labels == v].iloc[0], (labels == v).to_numpy())
            for v in values if (labels == v).any()]


def _num(s: str):
    try:
        return float(s)
    except ValueError:
        return None


def _grid_values(manifest: dict[str, Any], key: str) -> list:
    seen, out = set(), []
    for p in manifest.get("points", []):
        lab = _label(p.get(key))
        if lab not in seen:
            seen.add(lab)
            out.append(p.get(key))
    return out


def summarize(df, manifest: dict[str, Any], bins: int = 5):
    """The report table: one row for all runs, then one per value (or bin) of each key."""
    import pandas as pd

    runs = per_run(df)
    rows = [{"key": ALL, "value": "all", "x": np.nan, **group_stats(runs)}]
    for key in manifest.get("keys", []):
        if key not in runs:
            continue
        for g in groups(runs, key, manifest, bins):
            real = isinstance(g.x, (int, float, np.integer, np.floating)) \
                and not isinstance(g.x, (bool, np.bool_))
            x = float(g.x) if real else np.nan
            rows.append({"key": key, "value": g.label, "x": x, **group_stats(runs[g.mask])})
    return pd.DataFrame(rows)


def _fmt(m: float, lo: float, hi: float) -> str:
    if not np.isfinite(m):
        return "-"
    if not np.isfinite(lo):
        return f"{m:.3g}"
    return f"{m:.3g} [{lo:.3g}, {hi:.3g}]"


# -- what leaves the process: spreadsheet cells and terminal lines ----------------------

#: First characters that make a spreadsheet read a cell as a formula (OWASP's CSV
#: injection rule): = + - @, tab and carriage return
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")
_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^[-+]?(inf|nan)$")


def csv_cell(value: Any) -> Any:
    """``value`` safe in a spreadsheet: a string starting like a formula gets a leading
    ``'`` (the cell then shows as text); numbers, and strings that are plain numbers
    (``-1.5``, a sweep's value label), are left as they are."""
    if isinstance(value, str) and value.startswith(_FORMULA_START) \
            and not _NUMBER.match(value):
        return "'" + value
    return value


def to_csv(df) -> bytes:
    """``df`` as CSV bytes (pandas' quoting), every header and string cell through
    :func:`csv_cell`: a sweep's keys and values are the user's, and report.csv is
    opened in spreadsheets."""
    from pandas.api.types import is_numeric_dtype

    safe = df.rename(columns=lambda c: csv_cell(str(c)))
    for col in safe.columns:
        if not is_numeric_dtype(safe[col]):
            safe[col] = safe[col].map(csv_cell)
    return safe.to_csv(index=False).encode()


def format_table(table) -> str:
    """The report as aligned text, one line per group (control characters of a key or
    value escaped: the lines go to a terminal)."""
    head = ["key", "value", "n"] + [label for _, label in METRICS]
    body = [[printable(str(r["key"])), printable(str(r["value"])), str(r["n"])]
            + [_fmt(r[c], r[f"{c}_lo"], r[f"{c}_hi"]) for c, _ in METRICS]
            for _, r in table.iterrows()]
    widths = [max(len(row[i]) for row in [head] + body) for i in range(len(head))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip()
             for row in [head] + body]
    return "\n".join(lines)


def plot_key(table, key: str, path: Path, title: str = "") -> None:
    """Four panels (kill, escape, time to resolution, attacks per kill) against ``key``."""
    from matplotlib.figure import Figure

    from ..viz.style import literal
    from ..viz.style import STATE_COLORS, save_figure

    t = table[table["key"] == key]
    numeric = bool(len(t)) and bool(np.isfinite(t["x"].to_numpy(dtype=float)).all())
    xs = t["x"].to_numpy(dtype=float) if numeric else np.arange(len(t))
    fig = Figure(figsize=(9.0, 6.4), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True).ravel()
    colors = (STATE_COLORS[3], STATE_COLORS[1], STATE_COLORS[0], STATE_COLORS[2])
    for ax, (col, label), color in zip(axes, METRICS[:4], colors):
        m = t[col].to_numpy(dtype=float)
        lo, hi = t[f"{col}_lo"].to_numpy(dtype=float), t[f"{col}_hi"].to_numpy(dtype=float)
        err = np.vstack([np.where(np.isfinite(lo), m - lo, 0), np.where(np.isfinite(hi), hi - m, 0)])
        ax.errorbar(xs, m, yerr=err, fmt="o-" if numeric else "o", color=color, capsize=4,
                    lw=1.5, ms=5)  # categories: no line between them
        if not np.isfinite(m).any():
            ax.text(0.5, 0.5, "no run resolved before t_max" if col == "time_to_resolution"
                    else "no kill", transform=ax.transAxes, ha="center", va="center",
                    color="0.4")
        ax.set_ylabel(label)
        if ax in axes[2:]:
            ax.set_xlabel(literal(key))
        ax.grid(alpha=0.3)
        if not numeric:
            ax.set_xticks(xs, [literal(v) for v in t["value"]], rotation=20)
            ax.set_xlim(-0.5, len(xs) - 0.5)
        if col.endswith("_ratio"):
            ax.set_ylim(-0.03, 1.03)
    fig.suptitle(literal(title or f"{key}: mean and 95% CI over runs"))
    save_figure(fig, path)


def safe_name(key: str) -> str:
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in key)


# --- the tournament: a grid of two strategy keys as a matrix -----------------------------

#: (column, label, format) of each cell of the matrix.
MATRIX_METRICS = (("kill_ratio", "kill ratio", "{:.2f}"),
                  ("time_to_resolution", "time to resolution [s]", "{:.0f}"))


def matrix_keys(manifest: dict[str, Any]) -> tuple[str, str] | None:
    """The two keys of a grid of two strategy keys (``predators.strategy`` x
    ``prey.strategy``, the tournament), rows first as the spec writes them; else None."""
    random = set(manifest.get("random_keys", []))
    grid = [k for k in manifest.get("keys", []) if k not in random]
    if len(grid) == 2 and all(k.rsplit(".", 1)[-1] == "strategy" for k in grid):
        return grid[0], grid[1]
    return None


def matrix(df, manifest: dict[str, Any], rows: str, cols: str):
    """One row per cell of ``rows`` x ``cols`` (grid order): ``n``, then every figure of
    METRICS as in :func:`group_stats`, over the cell's runs."""
    import pandas as pd

    runs = per_run(df)
    out = []
    for r in _grid_values(manifest, rows):
        for c in _grid_values(manifest, cols):
            mask = (runs[rows].map(_label) == _label(r)) & (runs[cols].map(_label) == _label(c))
            if mask.any():
                out.append({rows: r, cols: c, **group_stats(runs[mask])})
    return pd.DataFrame(out)


def _cell(r, col: str, fmt: str) -> str:
    m, lo, hi = r[col], r[f"{col}_lo"], r[f"{col}_hi"]
    if not np.isfinite(m):
        return "-"
    if not np.isfinite(lo):
        return fmt.format(m)
    return f"{fmt.format(m)} [{fmt.format(lo)}, {fmt.format(hi)}]"


def format_matrix(cells, rows: str, cols: str) -> str:
    """The matrix as text, one block per figure: mean [95% CI] in each cell; the time's
    cells add how many runs resolved of the cell's."""
    cv = list(dict.fromkeys(cells[cols]))
    rv = list(dict.fromkeys(cells[rows]))
    blocks = []
    for col, label, fmt in MATRIX_METRICS:
        head = [printable(f"{label}: {rows} \\ {cols}")] + [printable(str(c)) for c in cv]
        body = []
        for r in rv:
            line = [printable(str(r))]
            for c in cv:
                hit = cells[(cells[rows] == r) & (cells[cols] == c)]
                if hit.empty:
                    line.append("")
                    continue
                h = hit.iloc[0]
                text = _cell(h, col, fmt)
                if col == "time_to_resolution":
                    text += f" ({h['time_to_resolution_n']}/{h['n']})"
                line.append(text)
            body.append(line)
        widths = [max(len(x[i]) for x in [head] + body) for i in range(len(head))]
        blocks.append("\n".join("  ".join(x.ljust(w) for x, w in zip(line, widths)).rstrip()
                                for line in [head] + body))
    return "\n\n".join(blocks)


def plot_matrix(cells, rows: str, cols: str, path: Path, title: str = "") -> None:
    """Two heatmaps of ``rows`` x ``cols``: the mean kill ratio and the mean time to
    resolution, each cell's mean and 95% interval written in it (and, for the time, the
    runs that resolved of the cell's)."""
    from matplotlib.figure import Figure

    from ..viz.style import literal
    from ..viz.style import save_figure

    cv = list(dict.fromkeys(cells[cols]))
    rv = list(dict.fromkeys(cells[rows]))
    fig = Figure(figsize=(4.6 + 2.3 * len(cv), 1.4 + 1.0 * len(rv)), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, (col, label, fmt), cmap in zip(axes, MATRIX_METRICS, ("Reds", "Blues")):
        grid = np.full((len(rv), len(cv)), np.nan)
        text = [["" for _ in cv] for _ in rv]
        for _, h in cells.iterrows():
            i, j = rv.index(h[rows]), cv.index(h[cols])
            grid[i, j] = h[col]
            m, lo, hi = h[col], h[f"{col}_lo"], h[f"{col}_hi"]
            if np.isfinite(m):
                text[i][j] = fmt.format(m) + ("" if not np.isfinite(lo) else
                                              f"\n[{fmt.format(lo)}, {fmt.format(hi)}]")
            else:
                text[i][j] = "-"
            if col == "time_to_resolution":
                text[i][j] += f"\n{h['time_to_resolution_n']}/{h['n']} resolved"
        finite = grid[np.isfinite(grid)]
        lo_, hi_ = (0.0, 1.0) if col == "kill_ratio" else \
            ((float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0))
        im = ax.imshow(np.ma.masked_invalid(grid), cmap=cmap, vmin=lo_,
                       vmax=hi_ if hi_ > lo_ else lo_ + 1.0, aspect="auto")
        for i in range(len(rv)):
            for j in range(len(cv)):
                v = grid[i, j]
                dark = np.isfinite(v) and (v - lo_) / ((hi_ - lo_) or 1.0) > 0.6
                ax.text(j, i, text[i][j], ha="center", va="center", fontsize=7.5,
                        color="white" if dark else "black")
        ax.set_xticks(range(len(cv)), [literal(c) for c in cv], rotation=20)
        ax.set_yticks(range(len(rv)), [literal(r) for r in rv])
        ax.set_xlabel(literal(cols))
        ax.set_ylabel(literal(rows))
        ax.set_title(f"mean {label}")
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.suptitle(literal(title or f"{rows} x {cols}: mean and 95% CI over runs"))
    save_figure(fig, path)
