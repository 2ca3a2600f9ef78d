"""Reading .rrd files back with Rerun's own reader (rerun.chunk.RrdReader)."""

import numpy as np
import pyarrow as pa
from rerun.chunk import RrdReader


def components(path):
    """{entity: {column: list of values in row order}} for every non-static chunk, rows
    sorted by the deck_time timeline."""
    rows: dict[str, list[tuple[float, dict]]] = {}
    for chunk in RrdReader(path).stream():
        if chunk.is_static:
            continue
        rb = chunk.to_record_batch()
        names = [n for n in rb.schema.names if n not in ('deck_time', 'log_time')]
        batch = {n: rb.column(n).to_pylist() for n in names}
        times = (rb.column('deck_time').cast(pa.int64()).to_numpy() * 1e-9
                 if 'deck_time' in rb.schema.names else np.full(chunk.num_rows, -1.0))
        for j in range(chunk.num_rows):
            rows.setdefault(chunk.entity_path, []).append(
                (float(times[j]), {k: v[j] for k, v in batch.items()}))
    out = {}
    for entity, items in rows.items():
        items.sort(key=lambda x: x[0])
        cols: dict[str, list] = {}
        for t, r in items:
            cols.setdefault('deck_time', []).append(t)
            for k, v in r.items():
                cols.setdefault(k, []).append(v)
        out[entity] = cols
    return out


def scalars(cols, name='Scalars:scalars'):
    return np.array([np.asarray(v, dtype=float) for v in cols[name]])


def points(cols, name='Points2D:positions'):
    return np.concatenate([np.asarray(v, dtype=float).reshape(-1, 2) for v in cols[name]])
