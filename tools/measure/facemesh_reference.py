"""Reference (measuring-only) implementation of the learned landmark path in
Python with onnxruntime, for checking the Rust one in src/encoder/learned/:
BlazeFace on the letterboxed photo, weighted NMS, a rotated 1.5x ROI from the
eye key points, Face Mesh on the 192x192 crop, then a second pass on the ROI
made from the first pass's landmarks.

    pip install onnxruntime pillow numpy
    python tools/measure/facemesh_reference.py photo.jpg ...
"""
import sys, json, math, os
import numpy as np
from PIL import Image
import onnxruntime as ort

MODELS = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'models')
det = ort.InferenceSession(os.path.join(MODELS, 'face_detection_short_range.onnx'))
lmk = ort.InferenceSession(os.path.join(MODELS, 'face_landmark.onnx'))


def anchors():
    out = []
    strides = [8, 16, 16, 16]
    n = 4
    min_s, max_s = 0.1484375, 0.75
    i = 0
    while i < n:
        # layers with equal stride share a feature map
        j = i
        cnt = 0
        while j < n and strides[j] == strides[i]:
            cnt += 2  # aspect 1.0 + interpolated
            j += 1
        fm = math.ceil(128 / strides[i])
        for y in range(fm):
            for x in range(fm):
                for _ in range(cnt):
                    out.append(((x + 0.5) / fm, (y + 0.5) / fm))
        i = j
    return np.array(out)


ANCH = anchors()
assert len(ANCH) == 896


def sigmoid(x):
    return 1 / (1 + np.exp(-np.clip(x, -100, 100)))


def detect(img):
    """img: HxWx3 float RGB 0..255. letterbox to square, 128."""
    h, w = img.shape[:2]
    s = max(h, w)
    pad = np.zeros((s, s, 3), np.float32)
    ox, oy = (s - w) // 2, (s - h) // 2
    pad[oy:oy + h, ox:ox + w] = img
    small = np.asarray(Image.fromarray(pad.astype(np.uint8)).resize((128, 128), Image.BILINEAR), np.float32)
    x = (small / 127.5 - 1.0)[None]
    reg, cls = det.run(None, {'input': x})
    reg, cls = reg[0], sigmoid(cls[0, :, 0])
    idx = np.where(cls > 0.5)[0]
    dets = []
    for k in idx:
        r = reg[k] / 128.0
        cx, cy = ANCH[k, 0] + r[0], ANCH[k, 1] + r[1]
        bw, bh = r[2], r[3]
        kps = [(ANCH[k, 0] + r[4 + 2 * j], ANCH[k, 1] + r[5 + 2 * j]) for j in range(6)]
        dets.append((cls[k], cx, cy, bw, bh, kps))
    dets.sort(key=lambda d: -d[0])
    # weighted NMS
    res = []
    used = [False] * len(dets)
    def iou(a, b):
        ax0, ay0, ax1, ay1 = a[1] - a[3] / 2, a[2] - a[4] / 2, a[1] + a[3] / 2, a[2] + a[4] / 2
        bx0, by0, bx1, by1 = b[1] - b[3] / 2, b[2] - b[4] / 2, b[1] + b[3] / 2, b[2] + b[4] / 2
        iw = max(0, min(ax1, bx1) - max(ax0, bx0)); ih = max(0, min(ay1, by1) - max(ay0, by0))
        inter = iw * ih
        return inter / (a[3] * a[4] + b[3] * b[4] - inter + 1e-9)
    for i, d in enumerate(dets):
        if used[i]:
            continue
        grp = [j for j in range(i, len(dets)) if not used[j] and iou(d, dets[j]) > 0.3]
        for j in grp:
            used[j] = True
        ws = np.array([dets[j][0] for j in grp])
        avg = lambda f: float(sum(wj * f(dets[j]) for wj, j in zip(ws, grp)) / ws.sum())
        kps = [(avg(lambda q: q[5][m][0]), avg(lambda q: q[5][m][1])) for m in range(6)]
        res.append((d[0], avg(lambda q: q[1]), avg(lambda q: q[2]), avg(lambda q: q[3]), avg(lambda q: q[4]), kps))
    # to image pixel coords
    out = []
    for sc, cx, cy, bw, bh, kps in res:
        out.append(dict(score=float(sc), cx=cx * s - ox, cy=cy * s - oy, w=bw * s, h=bh * s,
                        kps=[(kx * s - ox, ky * s - oy) for kx, ky in kps]))
    return out


def crop(img, cx, cy, size, angle, n=192):
    """Sample n x n from img: square of side size centred (cx,cy) rotated by angle (rad)."""
    h, w = img.shape[:2]
    u = (np.arange(n) + 0.5) / n - 0.5
    U, V = np.meshgrid(u, u)
    c, s = math.cos(angle), math.sin(angle)
    X = cx + size * (U * c - V * s)
    Y = cy + size * (U * s + V * c)
    # bilinear
    X0 = np.floor(X - 0.5).astype(int); Y0 = np.floor(Y - 0.5).astype(int)
    fx = X - 0.5 - X0; fy = Y - 0.5 - Y0
    def px(yy, xx):
        inside = (xx >= 0) & (xx < w) & (yy >= 0) & (yy < h)
        v = img[np.clip(yy, 0, h - 1), np.clip(xx, 0, w - 1)]
        return v * inside[..., None]
    out = (px(Y0, X0) * ((1 - fx) * (1 - fy))[..., None] + px(Y0, X0 + 1) * (fx * (1 - fy))[..., None]
           + px(Y0 + 1, X0) * ((1 - fx) * fy)[..., None] + px(Y0 + 1, X0 + 1) * (fx * fy)[..., None])
    return out


def landmarks(img, cx, cy, size, angle):
    patch = crop(img, cx, cy, size, angle)
    pts, flag = lmk.run(None, {'input_1': (patch / 255.0).astype(np.float32)[None]})
    pts = pts.reshape(468, 3)
    c, s = math.cos(angle), math.sin(angle)
    u = pts[:, 0] / 192 - 0.5; v = pts[:, 1] / 192 - 0.5
    X = cx + size * (u * c - v * s)
    Y = cy + size * (u * s + v * c)
    Z = pts[:, 2] / 192 * size
    return np.stack([X, Y, Z], 1), float(sigmoid(flag.ravel()[0]))


def roi_from_det(d):
    (rx, ry), (lx, ly) = d['kps'][0], d['kps'][1]
    angle = -math.atan2(-(ly - ry), lx - rx)  # rotation so eyes are horizontal
    size = max(d['w'], d['h']) * 1.5
    return d['cx'], d['cy'], size, angle


def roi_from_lm(p):
    # rotation from 33 (right eye outer) -> 263 (left eye outer)
    (rx, ry), (lx, ly) = p[33, :2], p[263, :2]
    angle = math.atan2(ly - ry, lx - rx)
    c, s = math.cos(-angle), math.sin(-angle)
    xy = p[:, :2]
    ctr0 = xy.mean(0)
    d = xy - ctr0
    rx_ = d[:, 0] * c - d[:, 1] * s
    ry_ = d[:, 0] * s + d[:, 1] * c
    x0, x1, y0, y1 = rx_.min(), rx_.max(), ry_.min(), ry_.max()
    mx, my = (x0 + x1) / 2, (y0 + y1) / 2
    c2, s2 = math.cos(angle), math.sin(angle)
    cx = ctr0[0] + mx * c2 - my * s2
    cy = ctr0[1] + mx * s2 + my * c2
    size = max(x1 - x0, y1 - y0) * 1.5
    return cx, cy, size, angle


def run(path, iters=2):
    img = np.asarray(Image.open(path).convert('RGB'), np.float32)
    ds = detect(img)
    if not ds:
        return None, ds
    roi = roi_from_det(ds[0])
    for _ in range(iters):
        p, f = landmarks(img, *roi)
        roi = roi_from_lm(p)
    return (p, f), ds


if __name__ == '__main__':
    out = {}
    for path in sys.argv[1:]:
        r, ds = run(path)
        out[path] = dict(detections=ds, face_score=r and r[1],
                         points=None if r is None else np.round(r[0], 3).tolist())
    json.dump(out, sys.stdout)
