#!/usr/bin/python3
"""Exit 0 when two HDF5 files hold the same datasets, bit for bit (attributes are not compared:
they carry wall times and hosts; nor is summary/solve_time_s, the planning times). Prints the first
differences otherwise."""
import sys

import h5py
import numpy as np


def datasets(f):
    out = {}
    f.visititems(lambda name, obj: out.__setitem__(name, obj[()])
                 if isinstance(obj, h5py.Dataset) and name != "summary/solve_time_s" else None)
    return out


def main(a_path, b_path):
    with h5py.File(a_path, "r") as a, h5py.File(b_path, "r") as b:
        da, db = datasets(a), datasets(b)
    problems = sorted(set(da) ^ set(db))
    for name in sorted(set(da) & set(db)):
        x, y = np.asarray(da[name]), np.asarray(db[name])
        if x.dtype == object or y.dtype == object:  # variable-length strings: compare the values
            same = x.shape == y.shape and list(x.ravel()) == list(y.ravel())
        else:
            same = x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes()
        if not same:
            problems.append(name)
    if problems:
        print(f"{len(problems)} datasets differ or are missing, e.g. {problems[:5]}")
        return 1
    print(f"{len(da)} datasets identical")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
