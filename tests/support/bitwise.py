"""Test helper: a sweep table's values as exact bit patterns, for bitwise comparisons."""

import numpy as np
import pandas as pd


def bits(table: pd.DataFrame) -> list[tuple]:
    """Every value of every row but the wall time; floats as their 8-byte patterns."""
    out = []
    for name in table.columns:
        if name == "wall_s":
            continue
        column = table[name]
        if pd.api.types.is_float_dtype(column):
            out.append(tuple(column.to_numpy().view(np.uint64).tolist()))
        else:
            out.append(tuple(column.astype(object).tolist()))
    return out
