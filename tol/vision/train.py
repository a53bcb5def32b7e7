"""Training the per-kind linear SVMs, measuring them on held-out renders, and model files.

Why scikit-learn's LinearSVC and not ``cv2.ml.SVM``: the paper used OpenCV's SVM with a
linear kernel, and a linear SVM is the same model whichever library fits it. LinearSVC
(liblinear) fits a linear SVM directly in the primal/dual without a kernel cache, is
deterministic for a given ``random_state``, and hands back the weight vector and bias,
which is all that the shipped model has to store: detection is then one dot product
in numpy, with no pickled or XML classifier to load. (OpenCV 5 has no ``cv2.ml``
module in the installed wheel anyway, and no HOGDescriptor: see ``detect.hog``.)

Training examples are the ROIs that the ROI search itself proposes on training renders
(labelled positive when they cover the ground-truth box's columns with IoU >= 0.5,
negative below 0.3; see :func:`match`), the ground-truth boxes slightly jittered (more
positives), and random background patches (negatives), so the SVM learns on what it
will be shown.
"""

from __future__ import annotations

import json
import time
import zipfile
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tol.core.errors import InputError
from tol.core.progress import Progress, clock
from tol.core.writing import atomic_path, writable_output
from tol.vision.camera import DEFAULT_HEIGHT, DEFAULT_WIDTH
from tol.vision.detect import (
    Box,
    Classifier,
    DetectorParams,
    VisionModel,
    detect,
    find_rois,
    hog_features,
)
from tol.vision.settings import EVAL_SCENES, KINDS, MODEL_PATH, TRAIN_SCENES

if TYPE_CHECKING:
    from tol.vision.dataset import Scene, VisionWorld

FORMAT = "tol-vision-model"
VERSION = 1
C = 0.5  # SVM regularisation: HOG vectors are block-normalised, no scaling is needed
POSITIVE_IOU, NEGATIVE_IOU, MATCH_IOU = 0.5, 0.3, 0.5
NEAR = 3.0  # m: "within 3 m" in the evaluation
PROBE = 3  # scenes per kind timed for the estimate, from a stream of their own


@dataclass
class Examples:
    """HOG vectors and labels (1 = the kind, 0 = not) gathered from scenes."""

    features: list[np.ndarray] = field(default_factory=list)
    labels: list[int] = field(default_factory=list)

    def add(self, features: np.ndarray, label: int) -> None:
        self.features.extend(features)
        self.labels.extend([label] * len(features))


def match(truth: Box | None, box: Box) -> float:
    """How well ``box`` stands for the ground truth: the IoU of their column ranges.

    Columns, not areas: the angle depends only on them, and a far robot is a strip one
    or two pixels tall whose exact rows mean nothing. Boxes sharing no row score 0.
    """
    return 0.0 if truth is None else truth.column_iou(box)


def gather(model: VisionModel, kind: str, items: Iterable[Scene],
           rng: np.random.Generator) -> Examples:
    """Training examples of one kind from labelled scenes."""
    ex = Examples()
    for s in items:
        h, w = s.image.shape[:2]
        rois = find_rois(s.image, kind, model.params)
        pos, neg = [], []
        for r in rois:
            iou = match(s.box, r)
            if iou >= POSITIVE_IOU:
                pos.append(r)
            elif iou < NEGATIVE_IOU:
                neg.append(r)
        if s.box is not None:
            pos.extend(_jitter(s.box, w, h, rng) for _ in range(2))
        neg.append(_background(s.box, w, h, rng))
        ex.add(hog_features(s.image, pos, model), 1)
        ex.add(hog_features(s.image, neg, model), 0)
    return ex


def _jitter(box: Box, w: int, h: int, rng: np.random.Generator) -> Box:
    """The box with each edge moved by up to 8 % of its size (at least a pixel)."""
    dx, dy = max(1, round(0.08 * box.width)), max(1, round(0.08 * box.height))
    x0, x1 = box.x0 + rng.integers(-dx, dx + 1), box.x1 + rng.integers(-dx, dx + 1)
    y0, y1 = box.y0 + rng.integers(-dy, dy + 1), box.y1 + rng.integers(-dy, dy + 1)
    x0, y0 = int(np.clip(x0, 0, w - 1)), int(np.clip(y0, 0, h - 1))
    return Box(x0, y0, int(np.clip(x1, x0 + 1, w)), int(np.clip(y1, y0 + 1, h)))


def _background(box: Box | None, w: int, h: int, rng: np.random.Generator) -> Box:
    """A random patch that does not overlap the positive much."""
    for _ in range(20):
        bw, bh = int(rng.integers(4, w // 2)), int(rng.integers(3, h // 2))
        x0, y0 = int(rng.integers(0, w - bw)), int(rng.integers(0, h - bh))
        patch = Box(x0, y0, x0 + bw, y0 + bh)
        if box is None or match(box, patch) < 0.1:
            return patch
    return patch


def train(seed: int = 0, n_scenes: int = TRAIN_SCENES, kinds: tuple[str, ...] = KINDS,
          params: DetectorParams | None = None, c: float = C,
          world: VisionWorld | None = None, progress: Progress | None = None) -> VisionModel:
    """Render ``n_scenes`` per kind from ``seed`` and fit one linear SVM per kind;
    ``progress`` counts the scenes rendered.

    The same seed gives the same model, bit for bit (renders, sampling and liblinear's
    coordinate order are all seeded).
    """
    from sklearn.svm import LinearSVC

    from tol.vision.dataset import make_world, scenes

    start = time.perf_counter()
    own = world is None
    world = world or make_world()
    model = VisionModel(params or DetectorParams(), {})
    counts = {}
    try:
        if progress is not None:
            _say_estimate(progress, world, kinds, seed, n_scenes, "fitting the SVMs",
                          lambda kind, s: gather(model, kind, [s], np.random.default_rng(0)))
        for done, kind in enumerate(kinds):
            rng = np.random.default_rng([seed, 7, KINDS.index(kind)])
            drawn = scenes(world, kind, n_scenes, seed, "train")
            ex = gather(model, kind, drawn if progress is None else
                        _counted(drawn, progress, done * n_scenes, kind), rng)
            x, y = np.asarray(ex.features, dtype=np.float64), np.asarray(ex.labels)
            # liblinear takes a 32-bit seed; the scenes above use all of ``seed``
            svm = LinearSVC(C=c, class_weight="balanced", random_state=seed % 2**32,
                            max_iter=20000, dual=True)
            svm.fit(x, y)
            model.classifiers[kind] = Classifier(svm.coef_[0].astype(np.float32),
                                                 float(svm.intercept_[0]))
            counts[kind] = {"scenes": n_scenes, "positives": int(y.sum()),
                            "negatives": int(len(y) - y.sum()),
                            "train_accuracy": float(svm.score(x, y))}
    finally:
        if own:
            world.close()
    model.meta = {"seed": seed, "C": c, "width": world.camera.width,
                  "height": world.camera.height, "kinds": counts,
                  "seconds": round(time.perf_counter() - start, 1)}
    return model


def _say_estimate(progress: Progress, world: VisionWorld, kinds: tuple[str, ...], seed: int,
                  n_scenes: int, after: str, work: Callable[[str, Scene], object]) -> None:
    """Before the scenes: how many, and about how long at the time ``PROBE`` scenes of
    each kind just took here with the same work (from a stream that training and
    evaluation never draw from); the progress clock then starts with the work."""
    from tol.vision.dataset import scenes

    warm = next(scenes(world, kinds[0], 1, seed, "probe"))  # the first render sets up GL
    work(kinds[0], warm)
    start = time.perf_counter()
    for kind in kinds:
        for s in scenes(world, kind, PROBE, seed, "probe"):
            work(kind, s)
    each = (time.perf_counter() - start) / (PROBE * len(kinds))
    total = n_scenes * len(kinds)
    more = f"; {after} comes on top" if after else ""
    progress.note(f"estimate: about {clock(total * each)} for {total} scenes ({each:.3f} s "
                  f"each, from {PROBE * len(kinds)} just now after one to warm up{more})")
    progress.restart()


def _counted(items: Iterable, progress: Progress, before: int, note: str) -> Iterator:
    for k, item in enumerate(items, 1):
        yield item
        progress.update(before + k, note)


def evaluate(model: VisionModel, seed: int = 0, n_scenes: int = EVAL_SCENES,
             kinds: tuple[str, ...] = KINDS, world: VisionWorld | None = None,
             progress: Progress | None = None) -> dict:
    """Precision, recall and angle error per kind on held-out renders.

    A detection is correct when it matches the positive's ground-truth box with
    IoU >= 0.5 (:func:`match`). Precision counts every accepted detection; recall counts the scenes
    with a positive where some detection was correct. The angle error is that of the
    best detection (what the sensor returns), over the positive scenes with any.
    ``progress`` counts the scenes.
    """
    from tol.vision.dataset import make_world, scenes
    own = world is None
    world = world or make_world(DEFAULT_WIDTH, DEFAULT_HEIGHT)
    out: dict = {"seed": seed, "scenes_per_kind": n_scenes}
    try:
        for kind in kinds:
            if kind not in model.classifiers:
                raise InputError(f"the model has no classifier for {kind!r}")
        if progress is not None:
            _say_estimate(progress, world, kinds, seed, n_scenes, "",
                          lambda kind, s: detect(s.image, kind, model))
        for done, kind in enumerate(kinds):
            drawn = scenes(world, kind, n_scenes, seed, "heldout")
            out[kind] = _evaluate_kind(model, kind, drawn if progress is None else
                                       _counted(drawn, progress, done * n_scenes, kind))
    finally:
        if own:
            world.close()
    return out


def _evaluate_kind(model: VisionModel, kind: str, items: Iterable[Scene]) -> dict:
    tp = fp = found = positives = 0
    errors, distances = [], []
    ms = []
    for s in items:
        t = time.perf_counter()
        dets = detect(s.image, kind, model)
        ms.append(1000 * (time.perf_counter() - t))
        good = [d for d in dets if match(s.box, d.box) >= MATCH_IOU]
        tp += len(good)
        fp += len(dets) - len(good)
        if s.box is not None:
            positives += 1
            found += bool(good)
            if dets:
                errors.append(abs(dets[0].alpha - s.alpha))
                distances.append(s.distance)
    errors_a, dist_a = np.asarray(errors), np.asarray(distances)
    near = errors_a[dist_a <= NEAR] if len(errors_a) else errors_a
    return {
        "precision": tp / (tp + fp) if tp + fp else 1.0,
        "recall": found / positives if positives else 1.0,
        "positives": positives,
        "detections": tp + fp,
        "false_positives": fp,
        "angle_error": _spread(errors_a),
        "angle_error_within_3m": _spread(near),
        "detect_ms": float(np.median(ms)) if ms else 0.0,
    }


def _spread(errors: np.ndarray) -> dict:
    if not len(errors):
        return {"n": 0, "median": None, "p90": None}
    return {"n": len(errors), "median": float(np.median(errors)),
            "p90": float(np.percentile(errors, 90))}


def _model_file(path: str | Path) -> Path:
    """A path a model may be written to: a ``.npz`` file name."""
    path = Path(path)
    if path.suffix != ".npz":
        raise InputError(f"{path}: a vision model file must end in .npz")
    return path


def train_to_file(path: str | Path, seed: int = 0, n_scenes: int = TRAIN_SCENES,
                  kinds: tuple[str, ...] = KINDS, progress: Progress | None = None
                  ) -> VisionModel:
    """:func:`train`, and write the model to ``path``: the path is checked first, so one
    that cannot be written costs no rendering, and a failed write is one line."""
    path = writable_output(_model_file(path))
    model = train(seed, n_scenes, kinds, progress=progress)
    try:
        save_model(model, path)
    except OSError as e:
        raise InputError(f"{path}: cannot write the model ({e.strerror or e})") from None
    return model


def save_model(model: VisionModel, path: str | Path) -> Path:
    """Write the model as a small .npz (weights, bias, parameters as JSON), atomically."""
    path = _model_file(path)
    arrays = {"format": np.array(FORMAT), "version": np.array(VERSION),
              "params": np.array(json.dumps(model.params.to_dict())),
              "meta": np.array(json.dumps(model.meta))}
    for kind, clf in model.classifiers.items():
        arrays[f"{kind}.weights"] = clf.weights.astype(np.float32)
        arrays[f"{kind}.bias"] = np.array(clf.bias)
        arrays[f"{kind}.threshold"] = np.array(clf.threshold)
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez_compressed(f, **arrays)
    return path


def load_model(path: str | Path | None = None) -> VisionModel:
    """The shipped model (``tol/data/vision_model.npz``), or the one at ``path``."""
    path = Path(path) if path is not None else MODEL_PATH
    if not path.is_file():
        raise InputError(f"{path}: no such vision model file")
    try:
        with np.load(path, allow_pickle=False) as f:
            if str(f["format"]) != FORMAT or int(f["version"]) != VERSION:
                raise InputError(f"{path}: not a {FORMAT} version {VERSION} file")
            params = DetectorParams.from_dict(json.loads(str(f["params"])))
            kinds = sorted({k.split(".")[0] for k in f.files if k.endswith(".weights")})
            classifiers = {k: Classifier(f[f"{k}.weights"].astype(np.float32),
                                         float(f[f"{k}.bias"]), float(f[f"{k}.threshold"]))
                           for k in kinds}
            meta = json.loads(str(f["meta"]))
    except (OSError, ValueError, KeyError, zipfile.BadZipFile) as e:
        if isinstance(e, InputError):
            raise
        raise InputError(f"{path}: not a readable vision model ({e})") from None
    model = VisionModel(params, classifiers, meta)
    n = model.n_features
    for kind, clf in classifiers.items():
        if clf.weights.shape != (n,):
            raise InputError(f"{path}: {kind} weights have shape {clf.weights.shape}, "
                             f"the HOG parameters give {n} features")
    return model
