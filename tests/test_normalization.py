"""Scale normalization: mesh_scale and the normalized signatures."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

from geodesic_tda.persistence import MeshGraph
from geodesic_tda.segmentation import (
    VertexSegmenter,
    mesh_scale,
    signatures,
)


def test_mesh_scale_area_and_diameter(humans):
    lm = humans[0]
    assert mesh_scale(lm, "area") == pytest.approx(np.sqrt(lm.mesh.area()))
    assert mesh_scale(lm, "none") == 1.0
    g = MeshGraph(lm.mesh)
    ecc = dijkstra(g.to_scipy(), indices=np.arange(0, lm.n_vertices, 7)).max(axis=1)
    diam = mesh_scale(g, "diameter")
    assert diam <= ecc.max() * (1 + 1e-12) or diam <= dijkstra(g.to_scipy()).max()
    assert diam >= 0.99 * ecc.max()  # farthest-point sweeps are near the true diameter


@pytest.mark.parametrize("normalize", ["area", "diameter"])
def test_signatures_are_scale_invariant(humans, normalize):
    lm = humans[1]
    bp = [0, 10, 200]
    a = signatures(lm, bp, normalize=normalize)
    b = signatures((lm.vertices * 3.5, lm.faces), bp, normalize=normalize)
    # the scaled copy rounds apart: the pair counts agree because no pair lies within
    # rounding of zero persistence, where one computation could keep it and the other not
    finite = np.isfinite(a.pairs[:, 1])
    assert np.diff(a.pairs[finite], axis=1).min() > 1e-9 * np.abs(a.pairs[finite]).max()
    assert np.array_equal(a.offsets, b.offsets)
    assert np.allclose(a.pairs, b.pairs)
    raw = MeshGraph(lm.mesh).diagrams(bp)
    assert np.allclose(a.pairs * a.metadata["scale"], raw.pairs)
    assert a.metadata["normalize"] == normalize


def test_normalize_errors(humans):
    with pytest.raises(ValueError, match="normalize must be one of"):
        mesh_scale(humans[0], "volume")
    with pytest.raises(ValueError, match="normalize must be one of"):
        VertexSegmenter(normalize="volume").fit(humans[:1])
