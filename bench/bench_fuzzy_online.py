"""Benchmark of one-pass fuzzy learning: partial_fit of one example against a batch refit.

Run (in the workspace environment, ``. scripts/env.sh``)::

    python bench/bench_fuzzy_online.py [--repeats 20] [--sizes 10,100,1000,5000]
                                       [--no-real] [--real-poses 97] [--json out.json]

Issue 18 goal: a MAX-MIN incremental update of one example at 12 x 16 inputs (192) and
2 outputs in <= 1 ms, whatever the number p of examples stored.  For each one-pass kind
and p in ``--sizes`` (random images: a noisy background and a few dark arm pixels, random
targets) the bench times, in the same run:

* ``update``: ``partial_fit`` of one example that leaves the COAT band where it is (the
  common case: its MIN pixel is not above the noise level, its MAX not below the
  information level), median over ``--repeats`` successive examples learned by one
  model fitted on p examples (so p to p + repeats stored);
* ``move``: ``partial_fit`` of one example that raises the noise level, so the band
  moves and the greatest solution is recomputed from the buffer (O(p), see
  :class:`fuzzy_core.eye_arm.fuzzy._FuzzyModel`);
* ``refit``: the baseline, ``fit`` on the p + 1 examples (learning one more example by
  refitting, what a batch learner does), and the ratio refit / update;
* ``mean``: the mean time per example of p ``partial_fit`` calls from an empty model
  (band moves included), with the number of moves.

Then (unless ``--no-real``) it counts how often the band moves on the real data of the
experiments (``eye_arm_nodes.experiments.data``: the 2D protocol, seeds 0-2, and the 3D
protocol, seed 0), learning the training pairs one at a time in teaching order.
Nothing is compared with a constant of this machine except the issue's 1 ms goal.
"""
from __future__ import annotations

import argparse
import copy
import json
from pathlib import Path
import statistics
import sys
import time

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'src' / 'fuzzy_core'))

import numpy as np  # noqa: E402

from fuzzy_core.eye_arm import make_model  # noqa: E402

KINDS = ('maxmin_alpha', 'maxmin_alpha_m', 'maxmin_alpha_0', 'maxmin_mbms', 'mbms',
         'maxt_frank')
M, N = 12 * 16, 2
GOAL_S = 1e-3


def images(p: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Random 12 x 16 eyes: background in [0, 0.15], 3-6 arm pixels in [0.5, 1]."""
    rng = np.random.default_rng(seed)
    X = rng.uniform(0.0, 0.15, size=(p, M))
    for k in range(p):
        idx = rng.choice(M, size=rng.integers(3, 7), replace=False)
        X[k, idx] = rng.uniform(0.5, 1.0, size=len(idx))
    return X, rng.uniform(0.0, 1.0, size=(p, N))


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def bench_kind(kind: str, p: int, X: np.ndarray, Y: np.ndarray, repeats: int) -> dict:
    template = make_model(kind)
    template.fit(X[:p], Y[:p])
    moving = np.maximum(X[p], 0.2)                  # MIN 0.2 > noise level (<= 0.15)
    y = Y[p]
    model = copy.deepcopy(template)
    upd, mov = [], []
    for r in range(repeats):                        # successive examples p + 1, p + 2, ...
        steady = X[p + r].copy()
        steady[0], steady[1] = 0.0, 1.0             # cannot move either band level
        upd.append(timed(lambda m=model, x=steady, r=r: m.partial_fit(x, Y[p + r])))
    assert model.band_moves == 0
    for _ in range(max(3, repeats // 4)):
        model = copy.deepcopy(template)
        mov.append(timed(lambda m=model: m.partial_fit(moving, y)))
        assert model.band_moves == 1
    refit = [timed(lambda: make_model(kind).fit(X[:p + 1], Y[:p + 1]))
             for _ in range(max(3, repeats // 4))]
    online = make_model(kind)
    t0 = time.perf_counter()
    for k in range(p):
        online.partial_fit(X[k], Y[k])
    mean = (time.perf_counter() - t0) / p
    return {'kind': kind, 'p': p, 'update_s': statistics.median(upd),
            'move_s': statistics.median(mov), 'refit_s': statistics.median(refit),
            'mean_s': mean, 'moves_in_mean': online.band_moves}


def band_moves_real(poses: int) -> list[dict]:
    """Band moves while learning the experiments' real training pairs one at a time."""
    from eye_arm_nodes.experiments.data import ExperimentConfig, collect_2d, collect_3d
    rows = []
    cases = [('2d', s) for s in (0, 1, 2)] + [('3d', 0)]
    for protocol, seed in cases:
        cfg = ExperimentConfig(seed=seed)
        data = (collect_2d(cfg, n_poses=poses) if protocol == '2d' else collect_3d(cfg))
        X, Y = data.X[data.train], data.Y[data.train]
        model = make_model('maxmin_alpha')
        moved_at = []
        t0 = time.perf_counter()
        for k, (x, y) in enumerate(zip(X, Y, strict=True)):
            before = model.band_moves
            model.partial_fit(x, y)
            if model.band_moves > before:
                moved_at.append(k + 1)
        online = time.perf_counter() - t0
        refit = timed(lambda X=X, Y=Y: make_model('maxmin_alpha').fit(X, Y))
        rows.append({'protocol': protocol, 'seed': seed, 'examples': len(X),
                     'eye': list(data.shape), 'band_moves': len(moved_at),
                     'moved_at': moved_at, 'harmonic_2Hp': 2 * float(np.sum(1.0 / np.arange(
                         1, len(X) + 1))), 'online_total_s': online,
                     'refit_once_s': refit})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--repeats', type=int, default=20)
    ap.add_argument('--sizes', default='10,100,1000,5000')
    ap.add_argument('--no-real', action='store_true', help='skip the real-data band count')
    ap.add_argument('--real-poses', type=int, default=97, help='2D teaching poses')
    ap.add_argument('--json', type=Path, default=None)
    args = ap.parse_args(argv)
    sizes = [int(v) for v in args.sizes.split(',')]
    X, Y = images(max(sizes) + args.repeats + 1, seed=0)
    rows = []
    print(f'one-pass update at {M} inputs, {N} outputs (goal <= {GOAL_S * 1e3:.0f} ms per '
          f'example); times in ms')
    print(f'{"kind":16s} {"p":>5s} {"update":>8s} {"goal":>4s} {"move":>8s} {"refit":>8s} '
          f'{"refit/update":>12s} {"mean":>8s} {"moves":>5s}')
    for kind in KINDS:
        for p in sizes:
            r = bench_kind(kind, p, X, Y, args.repeats)
            rows.append(r)
            print(f'{kind:16s} {p:5d} {r["update_s"] * 1e3:8.3f} '
                  f'{"yes" if r["update_s"] <= GOAL_S else "no":>4s} '
                  f'{r["move_s"] * 1e3:8.3f} {r["refit_s"] * 1e3:8.3f} '
                  f'{r["refit_s"] / r["update_s"]:12.1f} {r["mean_s"] * 1e3:8.3f} '
                  f'{r["moves_in_mean"]:5d}', flush=True)
    for kind in KINDS:
        upd = [r['update_s'] for r in rows if r['kind'] == kind]
        print(f'{kind}: update at p={sizes[-1]} / at p={sizes[0]}: {upd[-1] / upd[0]:.2f}')
    real = []
    if not args.no_real:
        print('\nCOAT band moves on the experiments\' real data (maxmin_alpha, training '
              'pairs in teaching order)')
        real = band_moves_real(args.real_poses)
        for r in real:
            print(f'{r["protocol"]} seed {r["seed"]}: {r["band_moves"]} moves in '
                  f'{r["examples"]} examples (2 H_p = {r["harmonic_2Hp"]:.1f} for random '
                  f'order), at examples {r["moved_at"]}; all {r["examples"]} partial_fit '
                  f'{r["online_total_s"] * 1e3:.1f} ms, one batch fit '
                  f'{r["refit_once_s"] * 1e3:.1f} ms')
    if args.json:
        args.json.write_text(json.dumps({'synthetic': rows, 'real': real}, indent=1))


if __name__ == '__main__':
    main()
