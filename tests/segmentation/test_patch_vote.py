"""Patches between sharp edges and the patch vote: against loops over the faces, on boxes."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import fast_segmenter as fast
from reference import face_patches, patch_vote_reference
from sklearn.base import clone

import geodesic_tda as gt
from geodesic_tda.geometry import sharp_patches
from geodesic_tda.segmentation import patch_vote


def _box(subdivisions: int = 2, extents=(1.0, 2.0, 3.0)) -> gt.Mesh:
    import trimesh

    box = trimesh.creation.box(extents=extents)
    for _ in range(subdivisions):
        box = box.subdivide()
    return gt.Mesh(np.array(box.vertices, dtype=np.float64), np.array(box.faces, dtype=np.int64))


def _inside(mesh, patch):
    """The vertices all of whose faces are in one patch."""
    first = np.full(mesh.n_vertices, -1)
    mixed = np.zeros(mesh.n_vertices, dtype=bool)
    for f, p in zip(mesh.faces, patch):
        for v in f:
            mixed[v] |= first[v] not in (-1, p)
            first[v] = p
    return (first >= 0) & ~mixed


def _same_partition(a, b):
    a, b = np.asarray(a), np.asarray(b)
    pairs = np.unique(np.stack([a, b], axis=1), axis=0)
    return len(pairs) == len(np.unique(a)) == len(np.unique(b))


def test_sharp_patches_against_a_loop_over_the_edges(humans, degenerate_mesh):
    box = _box()
    for mesh in (humans[0].mesh, box, degenerate_mesh):
        for angle in (0.0, 10.0, 20.0, 45.0, 100.0):
            np.testing.assert_array_equal(sharp_patches(mesh, angle), face_patches(mesh.vertices, mesh.faces, angle))
    # a box: its six sides at any angle under 90 degrees, one patch beyond
    assert np.unique(sharp_patches(box, 20.0)).size == 6 == np.unique(sharp_patches(box, 80.0)).size
    assert np.unique(sharp_patches(box, 100.0)).size == 1
    # the winding does not matter, all faces reversed or some
    F = box.faces
    flip = np.random.default_rng(0).random(len(F)) < 0.3
    for faces in (F[:, ::-1], np.where(flip[:, None], F[:, ::-1], F)):
        np.testing.assert_array_equal(sharp_patches((box.vertices, faces), 20.0), sharp_patches(box, 20.0))
    # a finer angle only cuts patches further
    coarse, fine = sharp_patches(humans[0].mesh, 40.0), sharp_patches(humans[0].mesh, 10.0)
    assert _same_partition(fine, np.stack([fine, coarse], axis=1) @ [1, fine.max() + 1])


def test_patch_vote_against_its_definition(humans):
    box = _box(4)
    rng = np.random.default_rng(1)
    side = sharp_patches(box, 20.0)
    cases = []
    for seed in range(4):  # each side one label, then a fifth of the vertices flipped at random
        r = np.random.default_rng(seed)
        truth_of_side = r.integers(0, 3, side.max() + 1)
        lab = np.full(box.n_vertices, -1)
        lab[box.faces.ravel()] = np.repeat(truth_of_side[side], 3)
        noisy = np.where(r.random(box.n_vertices) < 0.2, r.integers(0, 3, box.n_vertices), lab)
        cases.append((box, noisy))
    lm = humans[1]
    cases.append((lm.mesh, np.where(rng.random(lm.n_vertices) < 0.1, rng.integers(0, 9, lm.n_vertices),
                                    lm.vertex_labels)))
    with_unlabelled = cases[0][1].copy()
    with_unlabelled[::7] = -1
    cases.append((box, with_unlabelled))
    acted, patches = 0, {}
    for mesh, lab in cases:
        for angle, share, area in ((20.0, 0.6, 0.3), (20.0, 0.6, 1.0), (45.0, 0.8, 0.2), (5.0, 0.51, 0.5)):
            if (id(mesh), angle) not in patches:
                patches[id(mesh), angle] = face_patches(mesh.vertices, mesh.faces, angle)
            got = patch_vote(mesh, lab, angle=angle, min_share=share, max_area=area)
            np.testing.assert_array_equal(got, patch_vote_reference(mesh, lab, patches[id(mesh), angle], share, area))
            acted += int((got != lab).any())
    assert acted >= 8  # the cases do move labels
    # on the noisy box the vote restores each side's label inside it (every vertex whose faces
    # are all on one side), where a fifth of the vertices were flipped
    lab = cases[0][1]
    got = patch_vote(box, lab, max_area=1.0)
    truth = np.full(box.n_vertices, -1)
    truth[box.faces.ravel()] = np.repeat(np.random.default_rng(0).integers(0, 3, side.max() + 1)[side], 3)
    inside = _inside(box, side)
    assert (lab[inside] != truth[inside]).mean() > 0.05
    np.testing.assert_array_equal(got[inside], truth[inside])


def test_patch_vote_leaves_what_it_should():
    box = _box()
    side = sharp_patches(box, 20.0)
    lab = np.zeros(box.n_vertices, dtype=np.int64)
    one = np.unique(box.faces[side == 0])
    lab[one[: len(one) // 2]] = 1  # half of one side relabelled: no label holds 0.6 of it
    out = patch_vote(box, lab, max_area=1.0)
    np.testing.assert_array_equal(out[np.setdiff1d(np.arange(box.n_vertices), one)], 0)
    # the vote is idempotent, and a patch larger than max_area is left alone
    lab = np.zeros(box.n_vertices, dtype=np.int64)
    lab[box.faces[side == 1].ravel()] = 1
    once = patch_vote(box, lab, max_area=1.0)
    np.testing.assert_array_equal(patch_vote(box, once, max_area=1.0), once)
    flat = _box(4, extents=(1.0, 1.0, 0.01))  # two sides cover nearly all the area
    noisy = np.zeros(flat.n_vertices, dtype=np.int64)
    noisy[::5] = 1
    big = np.bincount(sharp_patches(flat, 20.0), flat.face_areas()) / flat.face_areas().sum()
    assert big.max() > 0.3
    out = patch_vote(flat, noisy)  # max_area 0.3: the two big sides keep their labels inside
    patch = sharp_patches(flat, 20.0)
    top = _inside(flat, patch) & np.isin(np.arange(flat.n_vertices), flat.faces[patch == int(np.argmax(big))])
    assert top.sum() > 10 and (noisy[top] == 1).any()
    np.testing.assert_array_equal(out[top], noisy[top])
    assert (patch_vote(flat, noisy, max_area=1.0)[top] == 0).all()  # which max_area 1 would not


def test_patch_vote_errors(humans):
    lm = humans[0]
    with pytest.raises(ValueError, match=r"angle must be a number of degrees in \[0, 180\), got float 180.0"):
        patch_vote(lm, lm.vertex_labels, angle=180.0)
    with pytest.raises(ValueError, match=r"angle must be a number of degrees in \[0, 180\)"):
        sharp_patches(lm, angle=True)
    with pytest.raises(ValueError, match=r"min_share must be a number in \(0.5, 1\], got float 0.5"):
        patch_vote(lm, lm.vertex_labels, min_share=0.5)
    with pytest.raises(ValueError, match=r"max_area must be a number in \(0.0, 1\], got int 0"):
        patch_vote(lm, lm.vertex_labels, max_area=0)
    with pytest.raises(TypeError, match="labels must be integer vertex labels"):
        patch_vote(lm, lm.vertex_labels.astype(float))
    with pytest.raises(ValueError, match="labels must have one label per vertex"):
        patch_vote(lm, lm.vertex_labels[:-1])


def test_segmenter_patch_vote_step(humans):
    # the patch vote is the last step; with it off, the rest is unchanged, and it acts on the
    # argmax of the other steps' result by swapping two probabilities of a row
    lm = humans[2]
    seg = fast(patch_angle=10.0).fit(humans[:2])
    assert seg.acting_steps()[-2:] == ["face vote", "patches"]
    P = seg.predict_proba(lm)
    plain = clone(seg).set_params(patch_vote=False)
    plain.__dict__.update({k: v for k, v in seg.__dict__.items() if k.endswith("_")})
    assert "patches" not in plain.acting_steps()
    Q = plain.predict_proba(lm)
    np.testing.assert_allclose(np.sort(P, axis=1), np.sort(Q, axis=1), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(P.argmax(axis=1), patch_vote(lm, Q.argmax(axis=1), angle=10.0))
    with pytest.raises(ValueError, match=r"patch_angle must be a number of degrees in \[0, 180\)"):
        fast(patch_angle=-1.0).fit(humans[:1])
    with pytest.raises(TypeError, match="patch_vote must be True or False"):
        fast(patch_vote=1).fit(humans[:1])
