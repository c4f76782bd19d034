"""Thinning (Lam, Lee & Suen 1992: skimage's tables, run by OpenCV), end points and junctions, segments between them."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

# scipy.ndimage and skimage are imported where used: they are a quarter second of every `cpgdraw` start
# (the command line imports this package for its defaults), and most commands never thin a picture

_NEIGHBOURS = np.array([[1, 1, 1], [1, 0, 1], [1, 1, 1]], np.float32)
_STEPS = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


@dataclass(frozen=True)
class Segment:
    """A pixel path (k, 2) of (row, col) between nodes; ends are junction ids or -1 for a free end."""

    pixels: np.ndarray
    end_nodes: tuple[int, int]
    closed: bool = False


def skeletonize(mask: np.ndarray) -> np.ndarray:
    """skimage's thin (Lam, Lee & Suen 1992) on the ink's bounding box only: same result, less work."""
    out = np.zeros_like(mask, dtype=bool)
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if len(rows) == 0:
        return out
    r0, r1 = max(rows[0] - 1, 0), rows[-1] + 2
    c0, c1 = max(cols[0] - 1, 0), cols[-1] + 2
    out[r0:r1, c0:c1] = thin(mask[r0:r1, c0:c1])
    return out


_WEIGHTS = np.array([[8, 4, 2], [16, 0, 1], [32, 64, 128]], np.float32)  # skimage's: each neighbour a bit


def thin(mask: np.ndarray) -> np.ndarray:
    """skimage.morphology.thin to the pixel, its two sub-iterations by OpenCV: each pixel's 8 neighbours as the
    bits of a byte (a correlation whose sums, at most 255, are exact), skimage's deletion tables looked up, until
    a pass deletes nothing (a test holds the two equal on the figures' ink and on random masks): a seventh of its
    time."""
    try:  # skimage's own deletion tables (not its public API: without them, its thin itself)
        from skimage.morphology._skeletonize import G123_LUT, G123P_LUT
    except ImportError:
        from skimage.morphology import thin as skimage_thin

        return skimage_thin(mask)
    keep = [np.where(table, 0, 1).astype(np.uint8) for table in (G123_LUT, G123P_LUT)]
    skel = np.ascontiguousarray(mask, dtype=bool).astype(np.uint8)
    before, now = -1, cv2.countNonZero(skel)
    while before != now:
        before = now
        for table in keep:
            neighbours = cv2.filter2D(skel, cv2.CV_8U, _WEIGHTS, borderType=cv2.BORDER_CONSTANT)
            skel = cv2.bitwise_and(skel, cv2.LUT(neighbours, table))
        now = cv2.countNonZero(skel)
    return skel.astype(bool)


def neighbour_count(skel: np.ndarray) -> np.ndarray:
    """Each skeleton pixel's skeleton neighbours (0 off the skeleton): OpenCV's sums, exact integers."""
    counts = cv2.filter2D(skel.astype(np.uint8), cv2.CV_8U, _NEIGHBOURS, borderType=cv2.BORDER_CONSTANT)
    return counts * skel


def junctions(skel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Junction clusters: label image (0 = none) and centroids (n, 2) in (row, col). A junction pixel has
    3 or more skeleton neighbours; touching junction pixels form one junction."""
    from scipy import ndimage

    junction = (neighbour_count(skel) >= 3) & skel
    labels, n = ndimage.label(junction, structure=np.ones((3, 3)))
    # each cluster's mean pixel: sums of whole pixel indices, exact in any order (ndimage.center_of_mass's values)
    rows, cols = np.nonzero(junction)
    which = labels[rows, cols]
    count = np.bincount(which, minlength=n + 1)[1:]
    centres = np.column_stack([np.bincount(which, weights=v, minlength=n + 1)[1:] / count for v in (rows, cols)])
    return labels, centres.reshape(-1, 2)


def end_points(skel: np.ndarray) -> np.ndarray:
    return np.argwhere((neighbour_count(skel) == 1) & skel)


def segments(skel: np.ndarray) -> tuple[list[Segment], np.ndarray]:
    """Split the skeleton at its junctions into ordered pixel paths; returns segments and junction centres."""
    from scipy import ndimage

    skel = skel.astype(bool)
    jlabels, jcentres = junctions(skel)
    body = skel & (jlabels == 0)
    grown = cv2.dilate((jlabels > 0).astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    labels, n = ndimage.label(body, structure=np.ones((3, 3)))
    out = []
    for pix in _pixels_by_label(labels, n):
        path, closed = _order_path(pix)
        ends = tuple(_touching_junction(p, jlabels, grown) for p in (path[0], path[-1]))
        out.append(Segment(path, ends, closed and ends == (-1, -1)))
    return out, jcentres


def _pixels_by_label(labels: np.ndarray, n: int) -> list[np.ndarray]:
    """np.argwhere(labels == k) for k = 1..n (row-major order), from one pass over the image."""
    if n == 0:
        return []
    pix = np.argwhere(labels)
    which = labels[pix[:, 0], pix[:, 1]]
    pix = pix[np.argsort(which, kind="stable")]
    return np.split(pix, np.cumsum(np.bincount(which, minlength=n + 1)[1:])[:-1])


def _touching_junction(p, jlabels: np.ndarray, grown: np.ndarray) -> int:
    r, c = p
    if not grown[r, c]:
        return -1
    window = jlabels[max(0, r - 1) : r + 2, max(0, c - 1) : c + 2]
    ids = window[window > 0]
    return int(ids[0]) - 1 if len(ids) else -1


def _order_path(pix: np.ndarray) -> tuple[np.ndarray, bool]:
    """Walk a thin connected pixel set from one end to the other (any pixel of a loop)."""
    cells = [(int(r), int(c)) for r, c in pix]
    index = {p: i for i, p in enumerate(cells)}
    neigh = [[index[(r + dr, c + dc)] for dr, dc in _STEPS if (r + dr, c + dc) in index] for r, c in cells]
    degree = np.array([len(n) for n in neigh])
    ends = np.flatnonzero(degree <= 1)
    start = int(ends[0]) if len(ends) else 0
    order, seen = [start], {start}
    current = start
    while True:
        nxt = [j for j in neigh[current] if j not in seen]
        if not nxt:
            break
        # prefer 4-connected steps so diagonal shortcuts don't skip pixels
        r, c = cells[current]
        nxt.sort(key=lambda j: abs(cells[j][0] - r) + abs(cells[j][1] - c))
        current = nxt[0]
        order.append(current)
        seen.add(current)
    return pix[order], len(ends) == 0
