"""Plain-text tables for the benchmarks: a header, a rule, then aligned rows."""

from __future__ import annotations


def print_table(table: list[list[str]]) -> None:
    """Print ``table`` (its first row the header): the first column left-aligned, the rest right."""
    widths = [max(len(row[i]) for row in table) for i in range(len(table[0]))]
    for i, row in enumerate(table):
        print("  ".join(c.ljust(w) if j == 0 else c.rjust(w) for j, (c, w) in enumerate(zip(row, widths))))
        if i == 0:
            print("  ".join("-" * w for w in widths))
