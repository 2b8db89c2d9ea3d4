"""Markdown tables of radial results, from metrics.json contents: one cell format for a
condition's figures, used by the sweep table and `scripts/radial_table.py`."""

from __future__ import annotations


def condition_cell(mean: dict, unreached: str = "–") -> str:
    """A condition's mean max deviation / mean execution time, and its success rate where it is
    below 100 %; `unreached` stands for a time that does not exist (no reach arrived)."""
    dev, time, ok = mean["max_deviation_m"], mean["execution_time_s"], mean["success"]
    text = ("–" if dev is None or dev != dev else f"{dev * 1e3:.1f} mm") + " / "
    text += unreached if time is None or time != time else f"{time:.2f} s"
    return text + (f" ({100 * ok:.0f} %)" if ok is not None and ok < 1 else "")


def sweep_markdown(field: str, rows: list[dict]) -> str:
    """A sweep (`protocols.sweep.run_sweep`) as a Markdown table: one row per value, one column
    per condition."""
    labels = list(rows[0]["conditions"])
    lines = [f"| {field} | " + " | ".join(labels) + " |", "|---" * (len(labels) + 1) + "|"]
    for row in rows:
        cells = [condition_cell(row["conditions"][label], "not reached") if label in row["conditions"] else "–"
                 for label in labels]
        lines.append(f"| {row['value']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
