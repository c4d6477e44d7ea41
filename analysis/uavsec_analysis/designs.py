"""Writes a design made outside uavsec (numpy arrays) in the layout `uavsec design import` reads.

    from uavsec_analysis.designs import write_design
    write_design("my_design.h5", q, p_s, p_u)    # plain HDF5: datasets q, p_s, p_u
    write_design("my_design.csv", q, p_s, p_u)   # CSV: x_m,y_m,p_s_w,p_u_w

q holds the trajectory q[0..N] in metres, as N+1 rows of (x, y) (2 x (N+1) is accepted too);
p_s and p_u hold the N slot powers in watts (slot n uses q[n]). See docs/formats.md, "Imported
designs".
"""
import math

import numpy as np


def _checked(q, p_s, p_u):
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or 2 not in q.shape:
        raise ValueError(f"q must be (N+1) x 2 or 2 x (N+1), not {q.shape}")
    if q.shape[1] != 2:
        q = q.T
    p_s = np.asarray(p_s, dtype=float).ravel()
    p_u = np.asarray(p_u, dtype=float).ravel()
    n = q.shape[0] - 1
    if p_s.size != n or p_u.size != n:
        raise ValueError(f"q has N+1 = {n + 1} points, so p_s and p_u need N = {n} values, "
                         f"not {p_s.size} and {p_u.size}")
    for name, a in (("q", q), ("p_s", p_s), ("p_u", p_u)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} holds a value that is not finite")
    return q, p_s, p_u


def write_design(path, q, p_s, p_u):
    """Writes q, p_s, p_u to `path`: CSV if it ends in .csv, else plain HDF5."""
    q, p_s, p_u = _checked(q, p_s, p_u)
    path = str(path)
    if path.endswith(".csv"):
        with open(path, "w") as out:
            out.write("# a design for `uavsec design import`: row 0 is q[0], row n is slot n\n")
            out.write("x_m,y_m,p_s_w,p_u_w\n")
            out.write(f"{q[0, 0]!r},{q[0, 1]!r},,\n")
            for n in range(1, q.shape[0]):
                # repr: the shortest text that reads back as the same double.
                out.write(f"{q[n, 0]!r},{q[n, 1]!r},{p_s[n - 1]!r},{p_u[n - 1]!r}\n")
        return
    import h5py
    with h5py.File(path, "w") as f:
        f.create_dataset("q", data=q)
        f.create_dataset("p_s", data=p_s)
        f.create_dataset("p_u", data=p_u)
