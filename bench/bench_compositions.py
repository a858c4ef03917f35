"""Benchmark of fuzzy_core compositions: MAX-MIN and Frank S-T against three baselines.

Run: ``python bench/bench_compositions.py [--repeats 5]``. Sizes: 88x192 o 192x3 (the
thesis' eye-arm training set: 88 images of 12x16 pixels, 3 joints) and 200x300 o 300x200.

Baselines, all measured in the same run (ratios, never machine constants):

* a naive triple Python loop written the way a MATLAB listing computes it (scalar
  ``min``/``max``; for S-T eqs. 3.9-3.10 with ``**`` and ``log``), timed on a row subset
  and scaled to all rows when the full loop would take too long (said in the table);
* ``skfuzzy.fuzzymath.fuzzy_ops.maxmin_composition`` (scikit-fuzzy, loaded from its module
  file because the package's ``__init__`` needs SciPy, which is not installed);
* numpy's own ``exp`` followed by ``log`` over the same p*m*n elements (for S-T).

Goals: >= 50x the naive loop, >= 5x scikit-fuzzy, Frank S-T <= 3x exp+log.
Every time is the best of several calls (ours: at least ``--repeats`` and at least 0.2 s
of calls; the naive loop: 3 runs), the same estimator on both sides of a ratio.
"""

import argparse
import importlib.util
import math
from pathlib import Path
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'src' / 'fuzzy_core'))

import numpy as np  # noqa: E402

from fuzzy_core.compositions import maxmin, st  # noqa: E402

SIZES = [(88, 192, 3), (200, 300, 200)]
NAIVE_BUDGET = 300_000  # inner iterations timed at most; the rest is scaled
NAIVE_REPEATS = 3
S_NAIVE = 10.0  # parameter of the naive Frank loop ((s - 1)**(m - 1) stays finite)
# (s_T, s_S); (10, 0.1) is the non-saturating choice of sec. 3.3.2 for 192 inputs
S_CASES = [(10.0, 10.0), (1e6, 1e6), (1e-6, 1e-6), (10.0, 0.1), (1.5, 1.5)]


MIN_TOTAL = 0.2  # seconds: a fast call is repeated until this much time is spent on it


def best_time(fn, repeats, min_total=MIN_TOTAL, max_repeats=2000):
    """Best of at least ``repeats`` calls, more (up to ``max_repeats``) until ``min_total``.

    On a shared 2-core machine a call of 0.3 ms timed 5 times can meet a load spike in
    every one; the best of a few hundred does not.
    """
    best, total, k = math.inf, 0.0, 0
    while k < repeats or (total < min_total and k < max_repeats):
        t0 = time.perf_counter()
        fn()
        dt = time.perf_counter() - t0
        best, total, k = min(best, dt), total + dt, k + 1
    return best


def load_skfuzzy_maxmin():
    spec = importlib.util.find_spec('skfuzzy')
    if spec is None or not spec.submodule_search_locations:
        return None
    path = Path(spec.submodule_search_locations[0]) / 'fuzzymath' / 'fuzzy_ops.py'
    if not path.exists():
        return None
    mspec = importlib.util.spec_from_file_location('_skfuzzy_fuzzy_ops', path)
    mod = importlib.util.module_from_spec(mspec)
    mspec.loader.exec_module(mod)
    return mod.maxmin_composition


def naive_maxmin(X, W):
    """``Y(k, j) = max(Y(k, j), min(X(k, i), W(i, j)))``, element by element."""
    p, m = len(X), len(X[0])
    n = len(W[0])
    Y = [[0.0] * n for _ in range(p)]
    for k in range(p):
        for j in range(n):
            for i in range(m):
                Y[k][j] = max(Y[k][j], min(X[k][i], W[i][j]))
    return Y


def naive_st(X, W, s):
    """Eqs. 3.9-3.10 as a MATLAB listing would compute them, one element at a time."""
    p, m = len(X), len(X[0])
    n = len(W[0])
    ln_s = math.log(s)
    Y = [[0.0] * n for _ in range(p)]
    for k in range(p):
        for j in range(n):
            prod = 1.0
            for i in range(m):
                t = math.log(1 + (s ** X[k][i] - 1) * (s ** W[i][j] - 1) / (s - 1)) / ln_s
                prod *= s ** (1 - t) - 1
            Y[k][j] = 1 - math.log(1 + prod / (s - 1) ** (m - 1)) / ln_s
    return Y


def time_naive(fn, X, W, *args):
    """Time a naive loop on a row subset within NAIVE_BUDGET; return (seconds, note, Y, rows).

    The best of NAIVE_REPEATS runs, the same estimator as ours (a single run would count
    the load of the machine in the baseline's favour).
    """
    p, m = X.shape
    n = W.shape[1]
    rows = max(1, min(p, NAIVE_BUDGET // (m * n)))
    Xl, Wl = X[:rows].tolist(), W.tolist()
    Y = fn(Xl, Wl, *args)
    t = best_time(lambda: fn(Xl, Wl, *args), NAIVE_REPEATS, min_total=0.0)
    note = 'full' if rows == p else f'{rows}/{p} rows, scaled'
    return t * p / rows, note, np.array(Y), rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--repeats', type=int, default=5)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    sk = load_skfuzzy_maxmin()
    rows = []
    for p, m, n in SIZES:
        X = rng.random((p, m))
        W = rng.random((m, n))
        A = rng.random((p, m, n))
        tag = f'{p}x{m} o {m}x{n}'
        # MAX-MIN
        t_mm = best_time(lambda X=X, W=W: maxmin(X, W), args.repeats)
        t_nv, note, Yn, r = time_naive(naive_maxmin, X, W)
        assert np.array_equal(Yn, maxmin(X[:r], W)), 'naive MAX-MIN disagrees'
        rows.append((tag, 'MAX-MIN', t_mm, 'naive loop (' + note + ')', t_nv))
        if sk is not None:
            t_sk = best_time(lambda X=X, W=W: sk(X, W), max(1, args.repeats // 2))
            assert np.array_equal(sk(X, W), maxmin(X, W)), 'skfuzzy disagrees'
            rows.append((tag, 'MAX-MIN', t_mm, 'skfuzzy maxmin_composition', t_sk))
        # S-T Frank, on dim inputs (grey images are mostly dark background) so that the
        # 192- and 300-input sums do not saturate at 1 and the naive check is meaningful
        X, W = 0.2 * X, 0.2 * W
        t_el = best_time(lambda A=A: np.log(np.exp(A)), args.repeats)
        t_st10 = best_time(lambda X=X, W=W: st(X, W, S_NAIVE, S_NAIVE), args.repeats)
        t_nv, note, Yn, r = time_naive(naive_st, X, W, S_NAIVE)
        err = float(np.abs(Yn - st(X[:r], W, S_NAIVE, S_NAIVE)).max())
        rows.append((tag, f'S-T s={S_NAIVE:g}', t_st10,
                     f'naive loop ({note}; max diff {err:.1e})', t_nv))
        for s_t, s_s in S_CASES:
            t_st = t_st10 if (s_t, s_s) == (S_NAIVE, S_NAIVE) else best_time(
                lambda X=X, W=W, a=s_t, b=s_s: st(X, W, a, b), args.repeats)
            rows.append((tag, f'S-T s_T={s_t:g} s_S={s_s:g}', t_st, 'numpy exp+log, p*m*n',
                         t_el))
    print(f'{"size":<18} {"ours":<22} {"ours ms":>8}  {"baseline":<46} {"base ms":>9} '
          f'{"ratio":>14} {"goal":>6} {"met":>4}')
    for tag, what, t_ours, base, t_base in rows:
        if base.startswith('numpy'):
            ratio, label, ok = t_ours / t_base, 'ours/base', t_ours / t_base <= 3.0
            goal = '<= 3'
        else:
            ratio, label, ok = t_base / t_ours, 'base/ours', None
            goal = '>= 5' if base.startswith('skfuzzy') else '>= 50'
            ok = ratio >= (5.0 if base.startswith('skfuzzy') else 50.0)
        print(f'{tag:<18} {what:<22} {t_ours * 1e3:8.3f}  {base:<46} {t_base * 1e3:9.3f} '
              f'{label:>9} {ratio:5.1f}x {goal:>6} {"yes" if ok else "NO":>4}')
    if sk is None:
        print('scikit-fuzzy not found: its comparison was skipped')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
