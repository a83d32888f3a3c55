"""Vectorizations of persistence diagrams as scikit-learn transformers.

:class:`Landscape`, :class:`Silhouette`, :class:`PersistenceImage`,
:class:`BettiCurve` and :class:`TopologicalVector` have the parameter names,
defaults and outputs of their ``gudhi.representations`` namesakes, so a GUDHI
pipeline switches by changing the import. :class:`DiagramSelector`,
:class:`DiagramScaler` and :class:`Clamping` are the preprocessing steps the
literature puts in front of them (drop or clamp the points at infinite death).

Every transformer takes a :class:`~geodesic_tda.DiagramSet` or a list of
``(m, 2)`` arrays. A whole set is computed in one batch over the flat pairs
and offsets, with no Python loop over diagrams: landscapes, silhouettes and
persistence images by the C++ kernels of ``geodesic_tda._core`` (over all
cores; the result does not depend on the thread count), the others in
vectorized numpy (only loops over chunks of diagrams, to bound memory, and
over the few output levels). Without the compiled extension, numpy versions
of the three C++ kernels stand in.

The modules: :mod:`.landscapes` (:class:`Landscape`, :class:`Silhouette`),
:mod:`.images` (:class:`PersistenceImage`), :mod:`.betti` (:class:`BettiCurve`),
:mod:`.topological_vector` (:class:`TopologicalVector`), :mod:`.points`
(:class:`PersistentPoints`, the segmenter's reading of the most persistent points), :mod:`.preprocessing`
(:class:`DiagramSelector`, :class:`DiagramScaler`, :class:`Clamping`), all on the shared
batch machinery of :mod:`.batch` (flat pairs, grids, padding, chunks, the C++ kernels).

Points at infinite death
------------------------
A set straight from the engine has one essential point ``(b, inf)`` per
diagram. What each vectorizer does with it:

=====================  ==============================  =========================================
transformer            GUDHI 3.13                      here
=====================  ==============================  =========================================
Landscape, Silhouette  ``nan`` in the output            ``ValueError`` saying how to drop/clamp
PersistenceImage       ``fit`` raises; ``transform``    the point contributes nothing (its
                       gives it zero mass               Gaussian sits at infinite persistence);
                                                        ``fit`` learns ranges from finite points
BettiCurve             ``transform`` counts it from     the same; ``fit`` learns the range from
                       its birth on; ``fit`` gives a    the finite coordinates
                       grid of ``-inf``
TopologicalVector      ``RuntimeError``                 extended reals: an essential point is at
                                                        infinite distance from everything finite
                                                        and from the diagonal, so a pair (essential,
                                                        q) scores ``pers(q) / 2`` and two essential
                                                        points score ``|b_p - b_q|``
=====================  ==============================  =========================================

The usual recipe is to drop them, ``DiagramSelector(use=True)``, or to clamp
their death to the largest filtration value (``0`` for ``f = -d_x``), which
keeps the eccentricity ``-b`` as a finite point:
``DiagramScaler(use=True, scalers=[([1], Clamping(maximum=0.0))])``.

Examples
--------
>>> import numpy as np
>>> from sklearn.pipeline import make_pipeline
>>> from geodesic_tda import DiagramSet
>>> from geodesic_tda.vectorize import DiagramSelector, Landscape
>>> ds = DiagramSet.from_list([np.array([[-3.0, np.inf], [-2.0, -1.0]]),
...                            np.array([[-2.5, np.inf], [-2.0, -0.5], [-1.5, -1.0]])])
>>> pipe = make_pipeline(DiagramSelector(use=True), Landscape(num_landscapes=2, resolution=4))
>>> pipe.fit_transform(ds).shape
(2, 8)
"""

from .betti import BettiCurve
from .images import PersistenceImage
from .landscapes import Landscape, Silhouette
from .points import PersistentPoints
from .preprocessing import Clamping, DiagramScaler, DiagramSelector
from .topological_vector import TopologicalVector

__all__ = [
    "Landscape",
    "Silhouette",
    "PersistenceImage",
    "BettiCurve",
    "TopologicalVector",
    "PersistentPoints",
    "DiagramSelector",
    "DiagramScaler",
    "Clamping",
]
