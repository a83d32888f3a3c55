"""Procedural humanoids: closed, labelled, human-like meshes, and their reposing.

:func:`make_humanoid` and :func:`make_humanoid_dataset` build figures from a skeleton of
rounded cones (:mod:`.sdf`), the built-in example of the demo and of the tests, which
need no external data; :func:`repose_humanoid` moves one into another pose by skinning,
keeping its triangulation. The part names are those of the Labeled PSB ``Human``
category, in the same order (:data:`~geodesic_tda.datasets.HUMAN_PARTS`), so the label
indices of a humanoid and of a PSB human mean the same part.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from .._validation import as_choice, as_positive_int, as_rng
from .._validation import describe as _describe
from ..mesh import Mesh
from .labels import LabeledMesh
from .psb import HUMAN_PARTS
from .sdf import Piece, polygonise

__all__ = ["HUMANOID_POSES", "make_humanoid", "make_humanoid_dataset", "repose_humanoid"]

# --------------------------------------------------------------------------- humanoid: geometry

#: Poses known to :func:`make_humanoid` (``"random"`` draws joint angles at random).
HUMANOID_POSES: tuple[str, ...] = ("neutral", "tpose", "walk", "arms_up", "sit", "random")

# Base joint angles in degrees: arm abduction (from hanging down, outwards), arm
# flexion (forwards), elbow bend, leg abduction, hip flexion, knee bend, torso
# lean (forwards). One value for both sides, or (left, right).
_POSES: dict[str, dict[str, Any]] = {
    "neutral": dict(arm_abd=36, arm_flex=0, elbow=12, leg_abd=7, hip_flex=0, knee=3, lean=0),
    "tpose": dict(arm_abd=88, arm_flex=0, elbow=2, leg_abd=7, hip_flex=0, knee=0, lean=0),
    "walk": dict(arm_abd=22, arm_flex=(-28, 28), elbow=(18, 30), leg_abd=4,
                 hip_flex=(24, -16), knee=(6, 35), lean=4),
    "arms_up": dict(arm_abd=150, arm_flex=8, elbow=10, leg_abd=8, hip_flex=0, knee=2, lean=0),
    "sit": dict(arm_abd=25, arm_flex=55, elbow=25, leg_abd=15, hip_flex=80, knee=80, lean=-4),
}
_RANDOM_RANGES = dict(arm_abd=(22, 150), arm_flex=(-35, 45), elbow=(0, 70), leg_abd=(5, 25),
                      hip_flex=(-20, 60), knee=(0, 70), lean=(-5, 10))


def _rot(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix about ``axis`` by ``angle`` radians (Rodrigues)."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


def _bend_rot(u: np.ndarray, toward: np.ndarray, angle: float) -> np.ndarray:
    """The rotation that turns unit vector ``u`` by ``angle`` radians toward ``toward``."""
    axis = np.cross(u, toward)
    if np.linalg.norm(axis) < 1e-6:
        axis = np.cross(u, [1.0, 0.0, 0.0])
    return _rot(axis, angle)


def _bend(u: np.ndarray, toward: np.ndarray, angle: float) -> np.ndarray:
    """Rotate unit vector ``u`` by ``angle`` radians toward direction ``toward``."""
    return _bend_rot(u, toward, angle) @ u


def _side(value, i):
    return value[i] if isinstance(value, (tuple, list)) else value


_ANGLE_KEYS = ("arm_abd", "arm_flex", "elbow", "leg_abd", "hip_flex", "knee")
_ANGLE_MIN = {"elbow": 0.0, "knee": 0.0, "arm_abd": 20.0, "leg_abd": 3.0}  # others: -90

#: The rigid bones of the humanoid skeleton, for :func:`repose_humanoid`: the torso
#: (with neck and head), then on each side (``_l`` is ``-x``, ``_r`` is ``+x``)
#: the six limb segments.
_BONES: tuple[str, ...] = ("torso",) + tuple(
    f"{b}_{s}" for s in ("l", "r") for b in ("upperarm", "lowerarm", "hand", "upperleg", "lowerleg", "foot")
)


def _skeleton(rng: np.random.Generator | None, pose: str, variation: float) -> tuple[list[Piece], dict]:
    """The pieces of a humanoid about 1.75 tall (``z`` up, facing ``+y``), and its parameters."""

    def jit(scale):  # a random factor around 1 (exactly 1 without rng)
        return 1.0 + (variation * scale * rng.uniform(-1, 1) if rng is not None else 0.0)

    def jit_deg(value, spread):
        return value + (variation * spread * rng.uniform(-1, 1) if rng is not None else 0.0)

    if pose == "random":
        if rng is None:
            raise ValueError("pose='random' needs random numbers: use variation > 0")
        angles = _random_angles(rng)
    else:
        angles = dict(_POSES[pose])
    ang = {}
    for key in _ANGLE_KEYS:
        lo = _ANGLE_MIN.get(key, -90.0)
        ang[key] = tuple(float(max(lo, jit_deg(_side(angles[key], s), 8.0))) for s in (0, 1))
    ang["lean"] = float(jit_deg(angles["lean"], 3.0))

    # lengths and thicknesses (left and right share them)
    L = dict(
        torso=0.48 * jit(0.06), shoulder=0.20 * jit(0.08), hip=0.095 * jit(0.08),
        upperarm=0.30 * jit(0.10), lowerarm=0.26 * jit(0.10), hand=0.15 * jit(0.10),
        upperleg=0.41 * jit(0.08), lowerleg=0.41 * jit(0.08), foot=0.22 * jit(0.08),
        neck=0.08 * jit(0.15), head=0.10 * jit(0.08),
    )
    T = dict(torso=jit(0.12), arm=jit(0.15), leg=jit(0.12), head=jit(0.08))
    toe_out = tuple(float(jit_deg(8.0, 6.0)) for _ in (0, 1))  # feet turned out, degrees
    pieces, _, _ = _build_skeleton(ang, L, T, toe_out)
    params = {"pose": pose, "angles_deg": ang, "lengths": L, "thickness": T, "toe_out_deg": toe_out}
    return pieces, params


def _random_angles(rng: np.random.Generator) -> dict[str, Any]:
    angles = {k: (float(rng.uniform(*r)), float(rng.uniform(*r))) for k, r in _RANDOM_RANGES.items()}
    angles["lean"] = angles["lean"][0]
    return angles


def _build_skeleton(ang: dict, L: dict, T: dict, toe_out: Sequence[float]):
    """The pieces of a humanoid with joint angles ``ang`` (degrees), lengths ``L``,
    thicknesses ``T`` and feet turned out by ``toe_out`` (degrees, left and right).

    Returns ``(pieces, piece_bone, frames)``: ``piece_bone[j]`` is the index in
    :data:`_BONES` of the bone that carries piece ``j``, and ``frames[b]`` is the
    ``(origin, rotation)`` of bone ``b``: its joint, and the rotation that takes
    the bone from its rest orientation (limbs hanging straight down, feet
    forwards, torso upright) to this pose.
    """
    up = np.array([0.0, 0.0, 1.0])
    fwd = np.array([0.0, 1.0, 0.0])
    lateral = np.array([1.0, 0.0, 0.0])
    pelvis = np.array([0.0, 0.0, L["upperleg"] + L["lowerleg"] + 0.13])
    lean = _rot(lateral, math.radians(ang["lean"]))  # tilts +z towards +y
    spine, front = lean @ up, lean @ fwd
    chest = pelvis + L["torso"] * spine  # the shoulder line
    waist = pelvis + 0.3 * L["torso"] * spine
    tt = T["torso"]
    pieces = [
        Piece(pelvis - 0.04 * spine, waist, 0.15 * tt, 0.13 * tt, "torso", axis=front, flat=0.7),
        Piece(waist, chest - 0.07 * spine, 0.13 * tt, 0.16 * tt, "torso", axis=front, flat=0.66),
        Piece(chest - 0.6 * L["shoulder"] * lateral - 0.04 * spine,
              chest + 0.6 * L["shoulder"] * lateral - 0.04 * spine,
              0.075 * tt, 0.075 * tt, "torso", axis=front, flat=0.8),
    ]
    th = T["head"]
    neck_top = chest + L["neck"] * spine
    pieces.append(Piece(chest - 0.03 * spine, neck_top, 0.05 * th, 0.047 * th, "head"))
    head_c = neck_top + 0.9 * L["head"] * spine
    pieces.append(Piece(head_c - 0.2 * L["head"] * spine, head_c + 0.25 * L["head"] * spine,
                        L["head"] * th, 0.93 * L["head"] * th, "head", axis=lateral, flat=0.85))
    piece_bone = [0] * len(pieces)
    frames: list[tuple[np.ndarray, np.ndarray]] = [(pelvis, lean)]
    ta, tl = T["arm"], T["leg"]
    for i, s in enumerate((-1.0, 1.0)):
        b0 = 1 + 6 * i
        # arm: hangs down, abducts outwards, flexes forwards; the elbow bends forwards
        abd, flex, elbow = (math.radians(ang[k][i]) for k in ("arm_abd", "arm_flex", "elbow"))
        d = lean @ (_rot(lateral, flex) @ np.array([s * math.sin(abd), 0.0, -math.cos(abd)]))
        R1 = lean @ _rot(lateral, flex) @ _rot(fwd, -s * abd)  # R1 @ (0, 0, -1) == d
        sh = chest + s * L["shoulder"] * lateral - 0.03 * spine
        el = sh + L["upperarm"] * d
        R2 = _bend_rot(d, front, elbow) @ R1
        d2 = _bend(d, front, elbow)  # == R2 @ (0, 0, -1)
        wr = el + L["lowerarm"] * d2
        pieces.append(Piece(sh, el, 0.052 * ta, 0.042 * ta, "upperarm"))
        pieces.append(Piece(el, wr, 0.041 * ta, 0.031 * ta, "lowerarm"))
        palm = np.cross(d2, front)
        if np.linalg.norm(palm) < 0.3:
            palm = np.cross(d2, lateral)
        pieces.append(Piece(wr + 0.015 * d2, wr + 0.7 * L["hand"] * d2, 0.042 * ta, 0.036 * ta,
                            "hand", axis=palm, flat=0.65))
        frames += [(sh, R1), (el, R2), (wr, R2)]
        # leg: abducts outwards, the hip flexes forwards, the knee bends backwards
        abd, flex, knee = (math.radians(ang[k][i]) for k in ("leg_abd", "hip_flex", "knee"))
        d = _rot(lateral, flex) @ np.array([s * math.sin(abd), 0.0, -math.cos(abd)])
        R4 = _rot(lateral, flex) @ _rot(fwd, -s * abd)
        hp = pelvis + s * L["hip"] * lateral - 0.03 * up
        kn = hp + L["upperleg"] * d
        R5 = _bend_rot(d, -fwd, knee) @ R4
        d2 = _bend(d, -fwd, knee)
        an = kn + L["lowerleg"] * d2
        pieces.append(Piece(hp, kn, 0.088 * tl, 0.06 * tl, "upperleg"))
        pieces.append(Piece(kn, an, 0.058 * tl, 0.04 * tl, "lowerleg"))
        # foot: from the heel forwards, square to the lower leg, toes slightly out
        fdir = _rot(up, -math.radians(s * toe_out[i])) @ fwd
        fdir = fdir - (fdir @ d2) * d2
        fdir /= np.linalg.norm(fdir)
        heel = an - 0.04 * fdir + 0.035 * d2
        pieces.append(Piece(heel, heel + 0.8 * L["foot"] * fdir, 0.045 * tl, 0.038 * tl, "foot",
                            axis=d2 - (d2 @ fdir) * fdir, flat=0.7))
        # the foot's frame: (toe direction, sideways, -down) against the rest (fwd, x, up)
        side = np.cross(fdir, -d2)
        frames += [(hp, R4), (kn, R5), (an, np.column_stack([side, fdir, -d2]))]
        piece_bone += [b0, b0 + 1, b0 + 2, b0 + 3, b0 + 4, b0 + 5]
    return pieces, piece_bone, frames


_R_MIN = 0.9  # thinnest radius, in grid spacings (more on a redraw)
_MIN_VERTICES = 1000
_MAX_VERTICES = 2_000_000


def make_humanoid(n_vertices: int = 5000, pose: str = "neutral", seed: Any = None,
                  variation: float = 1.0, return_labels: bool = True):
    """A procedural, closed, labelled human figure.

    The figure (height about 1.75, ``z`` up, facing ``+y``) is the smooth
    union of rounded cones along a skeleton (torso, neck and head, and on each
    side upper arm, lower arm, hand, upper leg, lower leg, foot), polygonised
    by marching tetrahedra on a grid whose spacing is chosen so the mesh has
    about ``n_vertices`` vertices, then relaxed (Laplacian steps projected
    back onto the surface). The result is one closed, manifold, genus-0
    triangle surface (this is checked; a failed draw is redrawn).

    Each vertex (face) takes the label of the skeleton piece whose field is
    smallest at the vertex (at the face centroid); the neck counts as head.
    Part names and label order are those of the Labeled PSB ``Human``
    category (:data:`HUMAN_PARTS`); left and right share a label, as in PSB.

    Parameters
    ----------
    n_vertices : int, default 5000
        Target vertex count (1000 to 2,000,000); the result is within about
        10%. The grid spacing ``h`` follows from it, and pieces thinner than
        ``0.9 h`` (wrists, hands, feet below about 3000 vertices) are
        thickened to ``0.9 h`` so that the surface stays in one piece.
    pose : str, default "neutral"
        One of :data:`HUMANOID_POSES`: ``"neutral"`` (arms slightly spread),
        ``"tpose"``, ``"walk"``, ``"arms_up"``, ``"sit"`` or ``"random"``
        (joint angles drawn at random, each side independently).
    seed : int, numpy Generator or None
        Randomness of the proportions (limb lengths and thicknesses, within
        about 10-15%) and of the joint angles (about 8 degrees around the
        pose). The same int gives the same mesh; ``None`` draws fresh
        randomness.
    variation : float, default 1.0
        Scale of the random variation; ``0`` gives the exact template (then
        the seed does not matter, except for ``pose="random"``).
    return_labels : bool, default True
        Return a :class:`LabeledMesh` (category ``"Humanoid"``); if False,
        only the :class:`~geodesic_tda.Mesh`.

    Returns
    -------
    LabeledMesh or Mesh

    Examples
    --------
    >>> from geodesic_tda.datasets import make_humanoid
    >>> h = make_humanoid(n_vertices=1500, pose="walk", seed=0)
    >>> h.part_names
    ('head', 'torso', 'upperarm', 'lowerarm', 'hand', 'upperleg', 'lowerleg', 'foot')
    >>> abs(h.n_vertices - 1500) < 0.15 * 1500, sorted(set(h.vertex_labels.tolist()))
    (True, [0, 1, 2, 3, 4, 5, 6, 7])
    """
    if isinstance(n_vertices, bool) or not isinstance(n_vertices, numbers.Integral):
        raise TypeError(f"n_vertices must be an int, got {_describe(n_vertices)}")
    n_vertices = int(n_vertices)
    if not _MIN_VERTICES <= n_vertices <= _MAX_VERTICES:
        raise ValueError(
            f"n_vertices must be between {_MIN_VERTICES} and {_MAX_VERTICES} (thinner limbs "
            f"need at least {_MIN_VERTICES} vertices to stay connected), got {n_vertices}"
        )
    pose = as_choice(pose, HUMANOID_POSES, "pose")
    if isinstance(variation, bool) or not isinstance(variation, numbers.Real) or not (0 <= variation <= 2):
        raise ValueError(f"variation must be a number in [0, 2], got {variation!r}")
    if not isinstance(return_labels, (bool, np.bool_)):
        raise TypeError(f"return_labels must be True or False, got {_describe(return_labels)}")
    rng = as_rng(seed, "seed")
    for attempt in range(8):
        use_rng = rng if (variation > 0 or pose == "random") else None
        pieces, params = _skeleton(use_rng, pose, float(variation))
        # a new draw of the variation, or (without variation) thicker thin parts
        r_min = _R_MIN + (0.0 if use_rng is not None else 0.1 * attempt)
        result = polygonise(pieces, n_vertices, r_min=r_min)
        if result is not None:
            break
    else:  # pragma: no cover - never seen: of 144 meshes (6 poses x 8 seeds x 1k, 2k, 5k vertices) none needed more than 3 draws
        raise RuntimeError(f"could not build a closed humanoid with pose {pose!r} in 8 draws")
    verts, faces, pieces = result
    mesh = Mesh(verts, faces, name=f"humanoid-{pose}")
    if not return_labels:
        return mesh
    names = HUMAN_PARTS
    part_index = np.array([names.index(p.part) for p in pieces])
    vl = part_index[np.argmin(np.stack([p.sdf(verts) for p in pieces], axis=1), axis=1)]
    cent = verts[faces].mean(axis=1)
    fl = part_index[np.argmin(np.stack([p.sdf(cent) for p in pieces], axis=1), axis=1)]
    params["attempts"] = attempt + 1
    return LabeledMesh(mesh, fl, names, vertex_labels=vl,
                       id=seed if isinstance(seed, numbers.Integral) else None,
                       category="Humanoid", metadata=params)


def make_humanoid_dataset(n_meshes: int, n_vertices: int = 5000, seed: Any = 0,
                          poses: Sequence[str] | None = None, variation: float = 1.0) -> list[LabeledMesh]:
    """Varied labelled humanoids for training and testing.

    Mesh ``i`` has pose ``poses[i % len(poses)]`` and its own random
    proportions and joint angles, drawn from an independent stream spawned
    from ``seed`` (the same seed gives the same list; mesh ``i`` does not
    depend on ``n_meshes``). Ids are ``0..n_meshes-1``.

    Parameters
    ----------
    n_meshes : int
    n_vertices : int, default 5000
        Target vertex count of each mesh (see :func:`make_humanoid`).
    seed : int or None, default 0
    poses : sequence of str, optional
        Default ``("neutral", "walk", "tpose", "arms_up", "sit", "random")``.
    variation : float, default 1.0

    Examples
    --------
    >>> from geodesic_tda.datasets import make_humanoid_dataset
    >>> ms = make_humanoid_dataset(2, n_vertices=1000, seed=1)
    >>> [m.metadata["pose"] for m in ms], [m.id for m in ms]
    (['neutral', 'walk'], [0, 1])
    """
    n_meshes = as_positive_int(n_meshes, "n_meshes")
    if poses is None:
        poses = ("neutral", "walk", "tpose", "arms_up", "sit", "random")
    if isinstance(poses, str) or not isinstance(poses, Iterable):
        raise TypeError(f"poses must be a sequence of pose names, got {_describe(poses)}")
    poses = tuple(poses)
    if not poses:
        raise ValueError("poses is empty: give at least one pose name")
    for p in poses:
        as_choice(p, HUMANOID_POSES, "poses[i]")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0):
        raise TypeError(f"seed must be a non-negative int or None, got {_describe(seed)}")
    children = np.random.SeedSequence(seed).spawn(n_meshes)
    out = []
    for i in range(n_meshes):
        h = make_humanoid(n_vertices, pose=poses[i % len(poses)], seed=np.random.default_rng(children[i]),
                          variation=variation)
        h.id = i
        out.append(h)
    return out


# --------------------------------------------------------------------------- humanoid: reposing


def _target_angles(current: dict, pose: Any, seed: Any) -> tuple[str, dict]:
    """The joint angles (degrees, per side) of ``pose``, from the humanoid's ``current`` ones."""
    if isinstance(pose, str):
        pose = as_choice(pose, HUMANOID_POSES, "pose")
        base = _random_angles(as_rng(seed, "seed")) if pose == "random" else _POSES[pose]
        name = pose
    elif isinstance(pose, dict):
        unknown = sorted(set(pose) - set(_ANGLE_KEYS) - {"lean"})
        if unknown:
            raise ValueError(
                f"pose has unknown joint angle {unknown[0]!r}: expected keys among "
                f"{', '.join(repr(k) for k in _ANGLE_KEYS + ('lean',))}"
            )
        base = {**current, **pose}
        name = "custom"
    else:
        raise TypeError(
            f"pose must be a pose name ({', '.join(repr(p) for p in HUMANOID_POSES)}) or a dict of "
            f"joint angles in degrees, got {_describe(pose)}"
        )
    ang = {}
    for key in _ANGLE_KEYS + ("lean",):
        value = base[key]
        sides = tuple(value) if isinstance(value, (tuple, list, np.ndarray)) else (value, value)
        if key == "lean":
            sides = sides[:1]
        elif len(sides) != 2:
            raise ValueError(f"pose[{key!r}] must be one angle or a (left, right) pair, got {value!r}")
        for v in sides:
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not np.isfinite(v):
                raise ValueError(f"pose[{key!r}] must be finite angles in degrees, got {value!r}")
        lo = _ANGLE_MIN.get(key, -90.0)
        ang[key] = float(sides[0]) if key == "lean" else tuple(float(max(lo, v)) for v in sides)
    return name, ang


def _skin_weights(verts: np.ndarray, faces: np.ndarray, vertex_labels: np.ndarray, pieces: list[Piece],
                  piece_bone: Sequence[int], blend: float) -> np.ndarray:
    """(n, n_bones) skinning weights: each vertex's bone, diffused over the mesh graph."""
    from scipy import sparse

    n = verts.shape[0]
    part = np.array([HUMAN_PARTS.index(p.part) for p in pieces])
    sdf = np.stack([p.sdf(verts) for p in pieces], axis=1)  # (n, pieces)
    own = (part[None, :] == vertex_labels[:, None]) | (vertex_labels[:, None] < 0)
    sdf = np.where(own, sdf, np.inf)  # the nearest piece of the vertex's own part
    bone = np.asarray(piece_bone)[np.argmin(sdf, axis=1)]
    W = np.zeros((n, len(_BONES)))
    W[np.arange(n), bone] = 1.0
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    A = sparse.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
    A = ((A + A.T) > 0).astype(np.float64)
    P = sparse.diags(1.0 / np.maximum(np.asarray(A.sum(axis=1)).ravel(), 1.0)) @ A
    edge = float(np.linalg.norm(verts[e[:, 0]] - verts[e[:, 1]], axis=1).mean())
    # a lazy random walk of t steps spreads over about edge * sqrt(t / 2)
    steps = int(min(500, math.ceil(2.0 * (blend / edge) ** 2))) if blend > 0 else 0
    for _ in range(steps):
        W = 0.5 * (W + P @ W)
    return W / W.sum(axis=1, keepdims=True)


def repose_humanoid(humanoid: LabeledMesh, pose: Any, seed: Any = None, blend: float = 0.04) -> LabeledMesh:
    """The same humanoid in another pose: same vertices, faces and labels, moved by skinning.

    :func:`make_humanoid` polygonises every pose afresh, so two of its poses
    have different triangulations. This function instead moves the vertices of
    an existing humanoid: it rebuilds the humanoid's skeleton (from the
    proportions and joint angles kept in ``humanoid.metadata``) in its pose and
    in the new one, and moves every vertex by linear blend skinning,
    ``v' = sum_b w_b(v) (R'_b R_b^T (v - o_b) + o'_b)`` over the 13 rigid bones
    (torso with head, and on each side upper arm, lower arm, hand, upper leg,
    lower leg, foot; ``o_b`` is the bone's joint and ``R_b`` its rotation).
    A vertex starts with weight 1 on the bone of the nearest skeleton piece of
    its own part; the weights are then diffused over the mesh graph over a
    distance of about ``blend``, so the surface bends smoothly at the joints.
    Vertex ``i`` of the result corresponds to vertex ``i`` of ``humanoid``:
    the pair is a "nearby shape" for :func:`geodesic_tda.stability.nearby_shapes`.

    Parameters
    ----------
    humanoid : LabeledMesh
        A mesh from :func:`make_humanoid` (or from this function).
    pose : str or dict
        A pose name of :data:`HUMANOID_POSES` (its template joint angles,
        without random variation; ``"random"`` draws them from ``seed``), or a
        dict of joint angles in degrees that replace the humanoid's own:
        keys ``"arm_abd"``, ``"arm_flex"``, ``"elbow"``, ``"leg_abd"``,
        ``"hip_flex"``, ``"knee"`` (one angle or a ``(left, right)`` pair) and
        ``"lean"`` (one angle), e.g. ``{"elbow": 40, "knee": (5, 30)}``.
    seed : int, numpy Generator or None
        Used only by ``pose="random"``.
    blend : float, default 0.04
        Width of the blending zone around the joints (the figure is about 1.75
        tall); ``0`` moves every vertex rigidly with its bone (then the surface
        tears at the joints).

    Returns
    -------
    LabeledMesh
        Same faces, labels, part names, id and category; ``metadata`` has the
        new ``"pose"`` (``"custom"`` for a dict) and ``"angles_deg"``, and
        ``"reposed_from"``, the pose of ``humanoid``.

    Raises
    ------
    ValueError
        ``humanoid`` lacks the skeleton metadata of :func:`make_humanoid`, or
        ``pose`` is not a known pose or valid angles.
    TypeError
        ``humanoid`` is not a LabeledMesh, or ``pose`` neither str nor dict.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.datasets import make_humanoid, repose_humanoid
    >>> h = make_humanoid(1200, pose="neutral", seed=0)
    >>> w = repose_humanoid(h, "walk")
    >>> np.array_equal(w.faces, h.faces), np.array_equal(w.vertex_labels, h.vertex_labels)
    (True, True)
    >>> w.metadata["pose"], w.metadata["reposed_from"]
    ('walk', 'neutral')
    """
    if not isinstance(humanoid, LabeledMesh):
        raise TypeError(f"humanoid must be a LabeledMesh from make_humanoid, got {_describe(humanoid)}")
    meta = humanoid.metadata
    missing = [k for k in ("angles_deg", "lengths", "thickness", "toe_out_deg") if k not in meta]
    if missing or humanoid.part_names != HUMAN_PARTS:
        raise ValueError(
            "humanoid must come from make_humanoid (its metadata holds the skeleton), but "
            + (f"its metadata lacks {', '.join(repr(k) for k in missing)}" if missing
               else f"its part names are {humanoid.part_names}")
        )
    if isinstance(blend, bool) or not isinstance(blend, numbers.Real) or not (np.isfinite(blend) and blend >= 0):
        raise ValueError(f"blend must be a finite number >= 0, got {blend!r}")
    name, ang = _target_angles(meta["angles_deg"], pose, seed)
    L, T, toe = meta["lengths"], meta["thickness"], meta["toe_out_deg"]
    pieces, piece_bone, src = _build_skeleton(meta["angles_deg"], L, T, toe)
    _, _, dst = _build_skeleton(ang, L, T, toe)
    v = humanoid.vertices
    W = _skin_weights(v, humanoid.faces, humanoid.vertex_labels, pieces, piece_bone, float(blend))
    out = np.zeros_like(v)
    for b, ((o, R), (o2, R2)) in enumerate(zip(src, dst)):
        sel = np.flatnonzero(W[:, b] > 1e-12)
        if sel.size:
            moved = (v[sel] - o) @ (R2 @ R.T).T + o2
            out[sel] += W[sel, b, None] * moved
    metadata = {**meta, "pose": name, "angles_deg": ang, "reposed_from": meta.get("pose")}
    mesh = Mesh(out, humanoid.faces, name=f"humanoid-{name}")
    return LabeledMesh(mesh, humanoid.face_labels, humanoid.part_names, vertex_labels=humanoid.vertex_labels,
                       id=humanoid.id, category=humanoid.category, metadata=metadata)
