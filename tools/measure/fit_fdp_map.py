"""Fits the table that maps MediaPipe Face Mesh landmarks to MPEG-4 FDP points
(src/encoder/mesh_fdp_table.rs) on the TUNING set only (the 12 people of
../shared/reference/faces/london_frll), and reports the error on the tuning set
(leave-one-out) and on the development set london_frll_dev, which is never used
for fitting or choosing anything.

Each FDP point is an affine combination of K mesh landmarks (weights summing to
1, so the mapping commutes with any similarity transform of the photo):
    p = sum_i w_i * landmark[c_i]
The K candidates are the landmarks nearest the truth point (median over the
tuning people, in pupil distances); the weights are least squares with a small
ridge. Left/right pairs share one set of weights on mirrored landmarks (the
canonical mesh is exactly symmetric; the permutation is computed from
canonical_face_model.obj). K in {1,2,3,4,6} and the ridge in {1e-3,1e-2,1e-1}
are chosen per point by leave-one-out error on the tuning set.

Input: a JSON file {"london_frll/001_03": [[x, y], ... 468], ...} of landmarks
as the Rust encoder computes them (MIMIC_LANDMARK_DUMP=FILE with
`cargo test --release --test encoder_reference`).

    python tools/measure/fit_fdp_map.py LANDMARKS.json --shared ../shared \
        --rust src/encoder/mesh_fdp_table.rs
"""
import argparse, glob, json, os
import numpy as np

PAIRS = [('2.11', '2.12'), ('2.13', '2.14'), ('3.1', '3.2'), ('3.3', '3.4'), ('3.5', '3.6'),
         ('3.7', '3.8'), ('3.11', '3.12'), ('4.1', '4.2'), ('4.3', '4.4'), ('4.5', '4.6'),
         ('5.3', '5.4'), ('8.3', '8.4'), ('8.10', '8.9'), ('9.1', '9.2'), ('9.5', '9.4'),
         ('10.1', '10.2'), ('10.5', '10.6'), ('11.3', '11.2')]
PARTNER = {a: b for a, b in PAIRS}
PARTNER.update({b: a for a, b in PAIRS})
DLIB28 = ["3.7", "3.8", "3.11", "3.12", "3.1", "3.2", "3.3", "3.4", "3.5", "3.6", "4.1", "4.2",
          "4.3", "4.4", "4.5", "4.6", "8.1", "8.2", "8.3", "8.4", "8.9", "8.10", "2.2", "2.3",
          "9.3", "9.15", "9.12", "2.1"]


def symmetry(obj_path):
    v = np.array([[float(x) for x in l.split()[1:4]] for l in open(obj_path) if l.startswith('v ')])
    m = v.copy()
    m[:, 0] *= -1
    d = np.linalg.norm(v[None, :, :] - m[:, None, :], axis=2)
    sym = d.argmin(1)
    assert d.min(1).max() < 1e-4 and (sym[sym] == np.arange(len(v))).all()
    return sym


def load(landmarks, faces, setname):
    out = {}
    for t in sorted(glob.glob(f'{faces}/{setname}/truth/*_front.json')):
        pid = os.path.basename(t)[:3]
        key = f'{setname}/{pid}_03'
        if landmarks.get(key) is None:
            continue
        out[pid] = (np.array(landmarks[key])[:, :2], json.load(open(t))['points'])
    return out


def ipd(tr):
    return float(np.hypot(*(np.array(tr['3.5']) - np.array(tr['3.6']))))


def samples(data, fid, sym):
    s = [(m, np.array(tr[fid]), ipd(tr)) for m, tr in data.values()]
    if fid in PARTNER:
        s += [(m[sym], np.array(tr[PARTNER[fid]]), ipd(tr)) for m, tr in data.values()]
    return s


def fit(S, K, lam):
    med = np.median([np.hypot(*(m - t).T) / s for m, t, s in S], 0)
    cand = np.argsort(med)[:K]
    if K == 1:
        return cand, np.array([1.0])
    A = np.vstack([((m[cand][1:] - m[cand][0]) / s).T for m, t, s in S])
    b = np.concatenate([(t - m[cand][0]) / s for m, t, s in S])
    a = np.linalg.solve(A.T @ A + lam * np.eye(K - 1), A.T @ b)
    return cand, np.concatenate([[1 - a.sum()], a])


def err(m, t, s, c, w):
    return float(np.hypot(*((w[:, None] * m[c]).sum(0) - t)) / s)


def loo(data, fid, K, lam, sym):
    es = []
    for pid in data:
        sub = {k: v for k, v in data.items() if k != pid}
        c, w = fit(samples(sub, fid, sym), K, lam)
        m, tr = data[pid]
        es.append(err(m, np.array(tr[fid]), ipd(tr), c, w))
    return float(np.mean(es))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('landmarks')
    ap.add_argument('--shared', default='../shared')
    ap.add_argument('--rust')
    a = ap.parse_args()
    faces = os.path.join(a.shared, 'reference/faces')
    sym = symmetry(os.path.join(faces, 'mediapipe_canonical/canonical_face_model.obj'))
    lm = json.load(open(a.landmarks))
    tune, dev = load(lm, faces, 'london_frll'), load(lm, faces, 'london_frll_dev')
    ids = list(next(iter(tune.values()))[1].keys())
    table, rows = {}, []
    for fid in ids:
        best = None
        for K in [1, 2, 3, 4, 6]:
            for lam in ([1e-3] if K == 1 else [1e-3, 1e-2, 1e-1]):
                e = loo(tune, fid, K, lam, sym)
                if best is None or e < best[0]:
                    best = (e, K, lam)
        c, w = fit(samples(tune, fid, sym), best[1], best[2])
        table[fid] = (c.tolist(), w.tolist())
        ev = lambda d: float(np.mean([err(m, np.array(tr[fid]), ipd(tr), c, w) for m, tr in d.values()]))
        rows.append((fid, best[0], ev(dev)))
        print(f'{fid:5s} K={best[1]} ridge={best[2]:g} tuning LOO {best[0]:.4f}  dev {rows[-1][2]:.4f}')
    for name, col in [('tuning (LOO)', 1), ('dev', 2)]:
        print(f'{name}: all {np.mean([r[col] for r in rows]):.4f}  dlib-28 '
              f'{np.mean([r[col] for r in rows if r[0] in DLIB28]):.4f}')
    if a.rust:
        write_rust(a.rust, table, sym)


def write_rust(path, table, sym):
    def key(f):
        g, i = f.split('.')
        return (int(g), int(i))
    lines = ['//! Generated by `tools/measure/fit_fdp_map.py` (fitted on the 12 people of',
             '//! `london_frll` only): each FDP point as an affine combination of Face Mesh',
             '//! landmarks, and the mesh\'s left/right permutation. Data only; do not edit',
             '//! by hand, re-run the script.', '',
             '/// The (landmark, weight) terms of one point.',
             "pub(super) type Terms = &'static [(u16, f32)];", '',
             '/// (FDP group, index, terms).',
             'pub(super) const FDP_FROM_MESH: &[(u8, u8, Terms)] = &[']
    for f in sorted(table, key=key):
        g, i = key(f)
        c, w = table[f]
        terms = ', '.join(f'({ci}, {wi:.5f})' for ci, wi in zip(c, w))
        lines.append(f'    ({g}, {i}, &[{terms}]),')
    lines.append('];')
    lines.append('')
    lines.append('/// `MIRROR[i]` is the landmark that mirrors landmark `i` across the face\'s')
    lines.append('/// midline (from the symmetric canonical mesh).')
    lines.append('pub(super) const MIRROR: [u16; 468] = [')
    for k in range(0, 468, 16):
        lines.append('    ' + ', '.join(str(int(x)) for x in sym[k:k + 16]) + ',')
    lines.append('];')
    open(path, 'w').write('\n'.join(lines) + '\n')


if __name__ == '__main__':
    main()
