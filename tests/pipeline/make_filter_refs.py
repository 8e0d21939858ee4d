#!/usr/bin/python3
"""make_filter_refs.py: reference data for tests/pipeline/test_filter.c.

Generates a few deterministic signals, filters them with SciPy's
    b, a = scipy.signal.butter(2, fc / (fs / 2))
    y = scipy.signal.filtfilt(b, a, x)          # padtype='odd', default padlen
and smooths some with singular spectrum analysis written here in NumPy
(numpy.linalg.eigh of the lag-covariance, first k components, diagonal
averaging), and writes each case as a small CSV in tests/pipeline/data/:
    # comment lines (how it was made, versions, fs, fc, b, a or L, k)
    x,y
    <%.17g>,<%.17g>
Run with Debian's python3-scipy:  /usr/bin/python3 tests/pipeline/make_filter_refs.py
The output is deterministic (fixed seeds); the files are committed.
"""
import os

import numpy as np
import scipy
import scipy.signal

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "data")


def header(kind, name, extra):
    lines = [
        f"# {kind} reference '{name}', made by tests/pipeline/make_filter_refs.py",
        f"# scipy {scipy.__version__}, numpy {np.__version__}",
    ]
    lines += [f"# {k}: {v}" for k, v in extra]
    return "\n".join(lines) + "\n"


def write(path, head, x, y):
    with open(path, "w") as f:
        f.write(head)
        f.write("x,y\n")
        for xi, yi in zip(x, y):
            f.write(f"{xi:.17g},{yi:.17g}\n")


def filtfilt_case(name, fs, fc, x, how):
    b, a = scipy.signal.butter(2, fc / (fs / 2))
    y = scipy.signal.filtfilt(b, a, x)
    head = header("filtfilt", name, [
        ("signal", how),
        ("call", "b, a = butter(2, fc / (fs / 2)); y = filtfilt(b, a, x)"),
        ("fs", f"{fs:.17g}"),
        ("fc", f"{fc:.17g}"),
        ("b", " ".join(f"{v:.17g}" for v in b)),
        ("a", " ".join(f"{v:.17g}" for v in a)),
    ])
    write(os.path.join(OUT, f"filtfilt_{name}.csv"), head, x, y)


def ssa(x, L, k):
    n = len(x)
    K = n - L + 1
    X = np.array([x[i:i + K] for i in range(L)])  # L x K
    w, U = np.linalg.eigh(X @ X.T)
    order = np.argsort(w)[::-1]
    Uk = U[:, order[:k]]
    Xk = Uk @ (Uk.T @ X)
    y = np.zeros(n)
    cnt = np.zeros(n)
    for i in range(L):
        y[i:i + K] += Xk[i]
        cnt[i:i + K] += 1
    return y / cnt, w[order]


def ssa_case(name, x, L, k, how):
    y, w = ssa(x, L, k)
    gap = (w[k - 1] - w[k]) / w[0] if k < L else 1.0
    head = header("ssa", name, [
        ("signal", how),
        ("method", "numpy.linalg.eigh of X X^T (X[i][j] = x[i+j], L x K), first k "
                   "eigenvectors, Y = U_k U_k^T X, diagonal averaging"),
        ("L", str(L)),
        ("k", str(k)),
        ("relative eigengap after k", f"{gap:.3g}"),
    ])
    write(os.path.join(OUT, f"ssa_{name}.csv"), head, x, y)


def main():
    os.makedirs(OUT, exist_ok=True)
    rng = np.random.default_rng(20261213)

    fs, n = 200.0, 300
    t = np.arange(n) / fs
    x = 0.9 + 0.05 * np.sin(2 * np.pi * 2 * t) + 0.004 * np.sin(2 * np.pi * 25 * t) + 0.3 * t
    filtfilt_case("marker_200hz", fs, 10.0, x,
                  "0.9 + 0.05 sin(2 pi 2 t) + 0.004 sin(2 pi 25 t) + 0.3 t, t = i / 200, n = 300")

    fs, n = 1000.0, 500
    step = np.where(np.arange(n) >= 200, 1500.0, 0.0)
    x = step + 20.0 * rng.standard_normal(n)
    filtfilt_case("force_step_1000hz", fs, 50.0, x,
                  "1500 N step at i = 200 plus N(0, 20^2) noise (numpy default_rng(20261213)), n = 500")

    fs, n = 100.0, 10
    x = np.array([0.0, 1.0, -2.0, 3.5, 0.25, -1.0, 4.0, 2.0, -0.5, 1.5])
    filtfilt_case("short_n10", fs, 6.0, x, "10 fixed values (n = padlen + 1, the shortest allowed)")

    fs, n = 100.0, 64
    x = rng.standard_normal(n)
    filtfilt_case("near_nyquist", fs, 45.0, x, "N(0, 1) noise, n = 64, fc at 0.9 of Nyquist")

    fs, n = 250.0, 322
    t = np.arange(n) / fs
    x = -5.9 + 9.5 * t + 0.02 * np.sin(2 * np.pi * 3.1 * t) + 0.002 * rng.standard_normal(n)
    filtfilt_case("sprint_250hz", fs, 12.0, x,
                  "-5.9 + 9.5 t + 0.02 sin(2 pi 3.1 t) + N(0, 0.002^2), t = i / 250, n = 322")

    n = 200
    t = np.arange(n)
    x = 0.5 * np.sin(2 * np.pi * t / 40) + 0.01 * t + 0.05 * rng.standard_normal(n)
    ssa_case("sine_trend_L20_k3", x, 20, 3,
             "0.5 sin(2 pi i / 40) + 0.01 i + N(0, 0.05^2), n = 200")
    x = 1.0 + 0.3 * np.sin(2 * np.pi * t / 25) + 0.1 * rng.standard_normal(n)
    ssa_case("sine_L30_k1", x, 30, 1, "1 + 0.3 sin(2 pi i / 25) + N(0, 0.1^2), n = 200")


if __name__ == "__main__":
    main()
