"""The paper's detector: a fast colour ROI search, then HOG features and a linear SVM.

1. ROI search. The image is downscaled (if wider than ``roi_width``), thresholded in
   HSV for the colour of the kind of thing sought (red for the target, the modules'
   blue for a robot), split into 8-connected regions (the blobs the paper outlines with
   contours; connected-component statistics give each one's box and pixel count in one
   call) and specks are dropped. Boxes near each other, relative to their size, are
   grouped: a robot's blue bricks are separated by white hinges, so its modules come
   out as several boxes that belong to one object.
2. Classification. Each ROI is cut out as a square around its box (so the window keeps
   the object's aspect ratio: a tall cylinder and a ball of the same colour differ
   mostly in shape), resized to a fixed window, described by HOG (see :func:`hog`),
   and scored by a linear SVM, w . h + b; a score above the threshold accepts it.

The angle comes from the box's horizontal extent, see :func:`box_alpha`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tol.brain.steering import BETA_DEG
from tol.vision.camera import angle_from_column

# OpenCV HSV: hue 0..180 (degrees / 2), saturation and value 0..255. The target is
# (0.85, 0.05, 0.05): hue 0. The modules are (0.04, 0.26, 0.72): hue ~110. Saturation
# keeps out the grey floor, the pale sky and the white hinges; the value floor keeps
# out near-black pixels whose hue is noise.
HSV_RANGES: dict[str, list[tuple[tuple[int, int, int], tuple[int, int, int]]]] = {
    "target": [((0, 110, 30), (8, 255, 255)), ((172, 110, 30), (180, 255, 255))],
    "robot": [((96, 110, 25), (128, 255, 255))],
}


@dataclass
class DetectorParams:
    """Everything about the ROI search and the features that a trained SVM depends on."""

    window: int = 32  # HOG window side, pixels
    block: int = 16  # pixels; a multiple of the cell
    stride: int = 8  # pixels between blocks; a multiple of the cell
    cell: int = 8
    bins: int = 9
    margin: float = 0.15  # extra border around an ROI, as a fraction of its longer side
    roi_width: int = 160  # the ROI search runs on images at most this wide
    min_pixels: int = 2  # smaller regions are specks
    # grouping: boxes closer than gap x the smaller one's height (or min_gap pixels) merge
    gap: dict[str, float] = field(default_factory=lambda: {"target": 0.15, "robot": 2.0})
    min_gap: int = 3
    size_ratio: float = 2.5  # apart boxes whose heights differ more are not grouped
    # ROIs shorter than this (at roi_width) are not classified: HOG has nothing to see;
    # at 160 pixels a target 4 m away is still ~7 pixels tall, a robot ~15 wide
    min_side: int = 5
    hsv: dict[str, list] = field(default_factory=lambda: {k: [list(map(list, r)) for r in v]
                                                          for k, v in HSV_RANGES.items()})

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}

    @classmethod
    def from_dict(cls, d: dict) -> DetectorParams:
        return cls(**{k: v for k, v in d.items() if k in cls.__dataclass_fields__})


@dataclass
class Classifier:
    """A linear SVM for one kind: accept when ``weights @ hog + bias > threshold``."""

    weights: np.ndarray
    bias: float
    threshold: float = 0.0


@dataclass
class VisionModel:
    """The trained detector: the parameters and one linear SVM per kind."""

    params: DetectorParams
    classifiers: dict[str, Classifier]
    meta: dict = field(default_factory=dict)  # how it was trained (seed, counts, ...)

    @property
    def n_features(self) -> int:
        return hog_size(self.params)


@dataclass(frozen=True)
class Box:
    """A pixel box, ``x1`` and ``y1`` exclusive; ``pixels`` is how many matched the colour."""

    x0: int
    y0: int
    x1: int
    y1: int
    pixels: int = 0

    @property
    def width(self) -> int:
        return self.x1 - self.x0

    @property
    def height(self) -> int:
        return self.y1 - self.y0

    def column_iou(self, other: Box) -> float:
        """Overlap of the two boxes' column ranges (0 if they share no row)."""
        if min(self.y1, other.y1) <= max(self.y0, other.y0):
            return 0.0
        inter = min(self.x1, other.x1) - max(self.x0, other.x0)
        if inter <= 0:
            return 0.0
        return inter / (max(self.x1, other.x1) - min(self.x0, other.x0))


@dataclass(frozen=True)
class Detection:
    """An accepted ROI: its box, the SVM score and the angle to it in degrees."""

    box: Box
    score: float
    alpha: float


def colour_mask(image: np.ndarray, kind: str, params: DetectorParams) -> np.ndarray:
    """Pixels (uint8 0/255) whose colour is that of ``kind``; ``image`` is RGB."""
    import cv2
    hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV)
    mask = np.zeros(hsv.shape[:2], dtype=np.uint8)
    for lo, hi in params.hsv[kind]:
        mask |= cv2.inRange(hsv, np.array(lo, dtype=np.uint8), np.array(hi, dtype=np.uint8))
    return mask


def find_rois(image: np.ndarray, kind: str, params: DetectorParams) -> list[Box]:
    """The fast ROI search: colour regions, grouped, as boxes in ``image`` pixels."""
    import cv2
    scale = max(1, image.shape[1] // params.roi_width)
    small = image if scale == 1 else cv2.resize(
        image, (image.shape[1] // scale, image.shape[0] // scale),
        interpolation=cv2.INTER_AREA)
    mask = colour_mask(small, kind, params)
    _, _, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    boxes = [Box(int(x), int(y), int(x + w), int(y + h), int(a))
             for x, y, w, h, a in stats[1:] if a >= params.min_pixels]
    if len(boxes) > 200:  # a flood of specks: keep the biggest, grouping is quadratic
        boxes = sorted(boxes, key=lambda b: -b.pixels)[:200]
    boxes = group_boxes(boxes, params.gap[kind], params.size_ratio, params.min_gap)
    boxes = [b for b in boxes if max(b.width, b.height) >= params.min_side]
    if scale > 1:
        h, w = image.shape[:2]
        boxes = [Box(b.x0 * scale, b.y0 * scale, min(w, b.x1 * scale), min(h, b.y1 * scale),
                     b.pixels * scale * scale) for b in boxes]
    return boxes


def group_boxes(boxes: list[Box], gap: float, size_ratio: float = 2.5,
                min_gap: int = 3) -> list[Box]:
    """Merge boxes that are close for their size, until no two are.

    Two boxes are close when the empty space between them, horizontally and vertically,
    is at most ``gap`` times the smaller one's height (or ``min_gap`` pixels for specks).
    Height, not width, is the robot's module size in a camera at module height: a robot
    seen edge on is a wide, low row of blue bricks with white hinges between them, about
    a brick apart. Boxes apart from each other whose heights differ by more than
    ``size_ratio`` are not merged, so a robot does not swallow a blue box beside it
    (blue distractors are several modules tall).
    """
    boxes = list(boxes)
    merged = True
    while merged and len(boxes) > 1:
        merged = False
        for i in range(len(boxes)):
            for j in range(i + 1, len(boxes)):
                a, b = boxes[i], boxes[j]
                sx = max(a.x0, b.x0) - min(a.x1, b.x1)  # <= 0 when they overlap
                sy = max(a.y0, b.y0) - min(a.y1, b.y1)
                limit = max(min_gap, gap * min(a.height, b.height))
                ratio = max(a.height, b.height) / max(1, min(a.height, b.height))
                alike = ratio <= size_ratio or min(a.height, b.height) <= min_gap
                if sx <= limit and sy <= limit and (max(sx, sy) <= 0 or alike):
                    boxes[i] = Box(min(a.x0, b.x0), min(a.y0, b.y0), max(a.x1, b.x1),
                                   max(a.y1, b.y1), a.pixels + b.pixels)
                    del boxes[j]
                    merged = True
                    break
            if merged:
                break
    return boxes


def roi_window(image: np.ndarray, box: Box, params: DetectorParams) -> np.ndarray:
    """The square around ``box`` (plus margin), resized to the HOG window.

    Parts outside the image are filled by repeating the border pixels, so an object cut
    by the image edge keeps its place in the window.
    """
    import cv2
    side = max(box.width, box.height) * (1 + 2 * params.margin)
    half = max(1, int(np.ceil(side / 2)))
    cx, cy = (box.x0 + box.x1) // 2, (box.y0 + box.y1) // 2
    x0, y0, x1, y1 = cx - half, cy - half, cx + half, cy + half
    h, w = image.shape[:2]
    pad = max(0, -x0, -y0, x1 - w, y1 - h)
    if pad:
        image = cv2.copyMakeBorder(image, pad, pad, pad, pad, cv2.BORDER_REPLICATE)
        x0, y0, x1, y1 = x0 + pad, y0 + pad, x1 + pad, y1 + pad
    crop = image[y0:y1, x0:x1]
    interp = cv2.INTER_AREA if crop.shape[0] > params.window else cv2.INTER_LINEAR
    return cv2.resize(crop, (params.window, params.window), interpolation=interp)


def hog_size(p: DetectorParams) -> int:
    """Length of the HOG vector: blocks x cells per block x bins."""
    blocks = (p.window - p.block) // p.stride + 1
    return blocks * blocks * (p.block // p.cell) ** 2 * p.bins


def hog(windows: np.ndarray, p: DetectorParams) -> np.ndarray:
    """HOG vectors of a stack of square RGB windows (n, window, window, 3) -> (n, size).

    OpenCV 5 moved ``cv2.HOGDescriptor`` to opencv_contrib (module xobjdetect), and the
    installed opencv-python-headless 5.x no longer has it, so this is Dalal and Triggs'
    descriptor in numpy with OpenCV's parameters and layout: centred [-1, 0, 1]
    gradients, at each pixel the colour channel with the strongest gradient, unsigned
    orientation (0-180 degrees) in ``bins`` bins with linear voting between the two
    nearest, cell histograms, blocks of cells moved by ``stride``, each block L2-Hys
    normalised (clipped at 0.2). Unlike OpenCV it does not spread votes between
    neighbouring cells or weight blocks by a Gaussian; for 32-pixel windows of flat
    coloured objects that detail does not matter, and the same code trains and detects.
    """
    n, w = windows.shape[0], p.window
    img = np.pad(windows.astype(np.float32), ((0, 0), (1, 1), (1, 1), (0, 0)), mode="edge")
    gx = img[:, 1:-1, 2:] - img[:, 1:-1, :-2]
    gy = img[:, 2:, 1:-1] - img[:, :-2, 1:-1]
    mag2 = gx * gx + gy * gy
    best = np.argmax(mag2, axis=-1)[..., None]
    gx = np.take_along_axis(gx, best, -1)[..., 0]
    gy = np.take_along_axis(gy, best, -1)[..., 0]
    mag = np.sqrt(np.take_along_axis(mag2, best, -1)[..., 0])
    angle = np.arctan2(gy, gx) % np.pi  # unsigned: a dark-to-light edge = light-to-dark
    pos = angle / (np.pi / p.bins) - 0.5  # bin centres at (k + 0.5) * width
    lower = np.floor(pos)
    frac = (pos - lower).astype(np.float32)
    lower = lower.astype(int) % p.bins
    upper = (lower + 1) % p.bins
    votes = np.zeros((n, w, w, p.bins), dtype=np.float32)
    np.put_along_axis(votes, lower[..., None], (mag * (1 - frac))[..., None], axis=-1)
    up = np.zeros_like(votes)
    np.put_along_axis(up, upper[..., None], (mag * frac)[..., None], axis=-1)
    votes += up
    c = w // p.cell
    cells = votes[:, :c * p.cell, :c * p.cell].reshape(n, c, p.cell, c, p.cell, p.bins)
    cells = cells.sum(axis=(2, 4))  # (n, c, c, bins)
    k, step = p.block // p.cell, p.stride // p.cell
    nb = (w - p.block) // p.stride + 1
    blocks = np.stack([cells[:, i * step:i * step + k, j * step:j * step + k].reshape(n, -1)
                       for i in range(nb) for j in range(nb)], axis=1)  # (n, blocks, k*k*bins)
    blocks /= np.sqrt((blocks ** 2).sum(-1, keepdims=True) + 1e-6)
    blocks = np.minimum(blocks, 0.2)
    blocks /= np.sqrt((blocks ** 2).sum(-1, keepdims=True) + 1e-6)
    return blocks.reshape(n, -1)


def hog_features(image: np.ndarray, boxes: list[Box], model: VisionModel) -> np.ndarray:
    """One HOG vector per box, shape (len(boxes), n_features), float32."""
    if not boxes:
        return np.zeros((0, model.n_features), dtype=np.float32)
    return hog(np.stack([roi_window(image, b, model.params) for b in boxes]), model.params)


def box_alpha(box: Box, n_columns: int, beta_deg: float = BETA_DEG) -> float:
    """The angle to the middle of the box's angular extent, in degrees.

    That is the mean of the angles of its left and right edges, not the angle of its
    centre column: under perspective a cylinder's edges are symmetric about its axis in
    angle, not in pixels, so the centre column of a target near the image side is off
    by up to ~2 degrees at 0.2 m. For a far or central object the two agree.
    """
    return float(np.mean(angle_from_column(np.array([box.x0, box.x1]), n_columns, beta_deg)))


def detect(image: np.ndarray, kind: str, model: VisionModel,
           beta_deg: float = BETA_DEG) -> list[Detection]:
    """Accepted detections of ``kind`` in an RGB image, best (highest score) first."""
    if kind not in model.classifiers:
        raise ValueError(f"the model has no classifier for {kind!r}")
    boxes = find_rois(image, kind, model.params)
    if not boxes:
        return []
    clf = model.classifiers[kind]
    scores = hog_features(image, boxes, model) @ clf.weights + clf.bias
    n = image.shape[1]
    found = [Detection(b, float(s), box_alpha(b, n, beta_deg))
             for b, s in zip(boxes, scores, strict=True) if s > clf.threshold]
    return sorted(found, key=lambda d: -d.score)
