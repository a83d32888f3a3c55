"""The segmenter: a scikit-learn classifier of the part label of every vertex of a mesh."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.validation import check_is_fitted

from .._validation import as_n_threads, as_proba, as_rng
from ..diagrams import DiagramSet
from ..geometry import laplacian
from ..geometry.decimate import decimate
from ..geometry.sampling import nearest_seed, spread_sample
from ..geometry.scale import mesh_scale
from ..normalization import normalized
from ..persistence import MeshGraph, SeveralComponentsWarning, as_graph
from . import alignment, assignment, checks, coverage, features, relabel, smoothing, training
from .features import PreparedMesh

__all__ = ["VertexSegmenter", "signed_count"]


def signed_count(n_vertices: int, budget: int | None) -> int:
    """How many vertices a segmenter with ``signature_budget=budget`` signs on a mesh of
    ``n_vertices``: all of them up to ``budget``, then ``max(1, budget**2 // n_vertices)``.

    Examples
    --------
    >>> from geodesic_tda.segmentation import signed_count
    >>> signed_count(5000, 9000), signed_count(25494, 9000), signed_count(25494, None)
    (5000, 3177, 25494)
    """
    n = int(n_vertices)
    if budget is None or n <= budget:
        return n
    return max(1, int(budget) ** 2 // n)


class VertexSegmenter(ClassifierMixin, BaseEstimator):
    """Predict the part label of every vertex of a mesh from its topological signature.

    ``fit`` samples labelled vertices of the training meshes and trains the classifier on
    their feature rows; ``predict_proba`` computes the feature row of every vertex of a
    mesh, classifies it and post-processes the probabilities over the mesh. Settings
    were chosen on the Labeled PSB benchmark: ``benchmarks/results/bench_segmentation.md``
    has the measurements behind each default, ``CHANGELOG.md`` their history.

    Pipeline
    --------
    Each stage is a public method, with the module that does the work:

    1. :meth:`prepare`: the normalized signatures (:mod:`~geodesic_tda.normalization`)
       and the per-vertex columns (:mod:`.features`) of a mesh, as a
       :class:`~geodesic_tda.segmentation.features.PreparedMesh`;
    2. :meth:`features`: the vectorized signatures beside those columns
       (:meth:`vectors`), with their neighbourhood averages (:meth:`averaging`,
       :mod:`~geodesic_tda.geometry.laplacian`); their layout is ``feature_layout_``;
    3. :meth:`classify`: the classifier's probabilities (with ``align_frame``,
       :mod:`.alignment`);
    4. :meth:`postprocess`: one label per branch (:mod:`.assignment`), smoothing
       (:mod:`.smoothing`), then the region steps of :mod:`.relabel`.

    Parameters
    ----------
    vectorizer : transformer, optional
        Diagrams to a 2-D array; default :func:`~geodesic_tda.segmentation.features.default_vectorizer`.
        Cloned at fit.
    classifier : classifier, optional
        Any scikit-learn classifier; default ``ExtraTreesClassifier(n_estimators=300)``
        drawing :func:`~.training.default_max_features` of the columns at each split.
        Cloned at fit.
    neighbourhood : tuple of float or tuple of int, default (0.016, 0.032)
        Feature averages appended to each row: floats in ``(0, 1)`` are heat diffusion
        radii in geodesic diameters (:func:`~geodesic_tda.geometry.heat_features`: the
        same piece of surface on any triangulation), ints are steps of neighbour averaging
        along edges (:func:`~geodesic_tda.geometry.neighbourhood_features`); ``()`` or None
        for none. Needs the signatures of every vertex of the training meshes.
    smoothing : {"vote", "crf", "none"} or None, default "vote"
        :func:`~geodesic_tda.segmentation.smooth_probabilities`' method; None is "none".
    smoothing_iter : int, default 20
    smoothing_strength : float, default 0.9
    smoothing_crease : float, default 3.0
        ``>= 0``; the smoothing averages less across concave creases, where parts tend to
        meet (the ``crease`` of :func:`~geodesic_tda.segmentation.smooth_probabilities`).
    normalize : {"diameter", "area", "none"}, default "diameter"
        The scale the signatures are divided by (:func:`~geodesic_tda.geometry.mesh_scale`).
    train_size : float or int, default 2000
        A fraction in ``(0, 1]`` of each mesh's labelled vertices, or a number of vertices
        per mesh (all if fewer). Vertices labelled ``-1`` are never used.
    balance : {None, "sample", "weight"}, default None
        ``"sample"`` draws ``train_size / n_parts`` vertices from each part of a mesh;
        ``"weight"`` passes balanced ``sample_weight`` to the classifier.
    diagram_options : dict, optional
        ``essential``, ``min_persistence``, ``max_pairs`` of :meth:`MeshGraph.diagrams`.
    random_state : int, Generator or None
        Seeds the vertex sampling and the default classifier.
    n_jobs : int, optional
        Threads for the engine and the default classifier.
    min_island : float, default 0.01
        Islands of a label smaller than this fraction of the vertices take the label
        around them (:func:`~geodesic_tda.segmentation.remove_islands`); 0 for none.
    distance_profile : int, default 20
        ``N > 0`` appends the quantiles at levels ``1/N .. 1`` and the mean of the geodesic
        distances from the vertex (:meth:`MeshGraph.distance_profile`, over the scale); 0
        for none. Read off the signatures' own Dijkstra runs.
    profile_weights : {"area", None}, default "area"
        How vertices count in the profile: by their share of the surface (the same on any
        triangulation), or once each.
    local_shape : bool, default True
        Append the local extrinsic shape (thickness and local PCA at 4 radii, 22 columns;
        :func:`~geodesic_tda.geometry.local_shape_features`).
    global_frame : bool, default True
        Append the coordinates in the principal frame (4 columns, mirror-invariant;
        :func:`~geodesic_tda.geometry.frame_features`).
    mesh_frame : bool, default True
        Append the position and the outward normal in the mesh's own axes (6 columns;
        :func:`~geodesic_tda.geometry.mesh_frame_features`): which way is up, where the
        training meshes share an orientation. They do not change when a mesh is moved or
        scaled, but they do when it is rotated.
    branches : bool, default False
        Append the branch each vertex is on (7 columns;
        :func:`~geodesic_tda.geometry.branch_features`).
    merge_exclusive : bool, default True
        First, fold the probability of a class into a class it never occurs beside on a
        training mesh (:func:`~geodesic_tda.segmentation.merge_exclusive`, ``exclusive_``):
        the same part named differently by the meshes' annotators.
    harmonize_names : bool, default False
        In ``fit``, where the training meshes' vocabularies differ (some mesh lacks a name
        another uses), give a mesh's part the name the other meshes use for it before the
        classifier is fitted: each mesh's sampled rows are predicted by a classifier fitted
        on the others (three folds of meshes; the default extra trees with 100 trees, or a
        clone of ``classifier``), and a part mostly predicted as a name its mesh lacks takes
        it, where that classifier knew the part's own name, agrees with the mesh's other
        rows at least half the time and proposes no mesh the opposite renaming
        (:func:`~geodesic_tda.segmentation.harmonize_names`, ``renamed_``). The
        post-processing's counts (regions, branches, exclusive names) are learned from the
        renamed labels. Where every training mesh uses every name, it does nothing.
    split_regions : bool, default True
        After island removal, where a label has fewer regions than in the training meshes,
        cut its regions at their least confident neck (:func:`~geodesic_tda.segmentation.split_regions`):
        two parts of one label joined through a band the classifier was unsure of.
    split_margin : float, default 0.5
        The neck's vertices have a margin (their label's probability over the next) up to
        this, in ``(0, 1]``.
    assign_regions : bool, default True
        Relabel whole regions so that each part has as many regions as in the training
        meshes (:func:`~geodesic_tda.segmentation.assign_regions`, ``region_counts_``).
    assign_branches : bool, default True
        Give each branch of the shape one label by a min-cost assignment
        (:func:`~geodesic_tda.segmentation.assign_branches`), where the training meshes'
        branches are single parts (``branch_purity_ >= BRANCH_PURITY``); afterwards a
        region of a branch's label that touches no branch of that label takes the label
        around it (:func:`~geodesic_tda.segmentation.attach_branch_parts`).
    branch_layout : float, default 0.2
        Weight of where the branches sit around the trunk in that assignment
        (``branch_layout_``); 0 for none.
    align_frame : bool, default False
        Orient the frame's axes by the parts (:mod:`.alignment`); needs ``global_frame``.
    orient_training : {"auto", True, False}, default "auto"
        In ``fit``, turn each training mesh's ``mesh_frame`` columns by the proper rotation
        that brings its parts' centroids nearest the other training meshes' (Kabsch), into
        the orientation most of them share
        (:func:`~geodesic_tda.segmentation.alignment.orient_training_meshes`,
        ``training_rotations_``); a new mesh is taken as given. Training meshes given in
        mixed orientations then teach one convention. "auto" turns them only where an inner
        cross-validation over the training meshes, each held-out mesh taken as given,
        says it helps (:func:`~geodesic_tda.segmentation.training.orient_training`,
        ``orientation_scores_``). Nothing without ``mesh_frame``.
    coverage : bool, default True
        First of the post-processing: a part that every training mesh has is kept within
        the share of the surface it covers on them, from the least to the most, each end
        moved out by that range's width (``coverage_``): where the classifier gives a new
        mesh less (more) of it, its probabilities are multiplied by the one factor that
        brings it to that range (:func:`~geodesic_tda.segmentation.coverage.fit_coverage`).
    face_vote : bool, default True
        Then each vertex takes the area-weighted majority label of its faces
        (:func:`~geodesic_tda.segmentation.face_vote`), the rule of per-face ground truth.
    patch_vote : bool, default True
        Last, a patch between sharp edges (bent over by more than ``patch_angle`` degrees)
        of at most 0.3 of the surface whose faces are mostly (0.6 of its area) of one label
        takes that label throughout (:func:`~geodesic_tda.segmentation.patch_vote`): a
        machined part's sides each belong to one part.
    patch_angle : float, default 20.0
        In ``[0, 180)``.
    keep_apart : bool, default True
        The face vote and the patch vote do not join two regions of one label (of at least
        1% of the vertices each) that the steps before them kept apart: the moves that would
        are undone (:func:`~geodesic_tda.segmentation.keep_apart`).
    metric : {"graph", "fmm"}, default "graph"
        How the geodesic distances of the signatures, the profiles, the scale and the branches
        are measured (:class:`~geodesic_tda.MeshGraph`'s ``metric``): along the edges, or by
        fast marching on the triangles (the surface's distance, much less dependent on the
        triangulation; about twice the cost).
    max_vertices : int or None, default None
        A mesh with more vertices is signed and classified on a quadric-decimated copy of
        that many (:func:`~geodesic_tda.geometry.decimate`; training labels by majority over
        each small vertex's original vertices), the probabilities brought back to every
        vertex through the collapse map and post-processed on the mesh itself: the cost of
        the all-vertex signatures grows as ``n^2 log n``; None signs every vertex.
    signature_budget : int or None, default 9000
        ``N``: a mesh prepared whole (not decimated) of ``n > N`` vertices is signed at
        ``N**2 // n`` vertices spread over its surface (:func:`signed_count`,
        :func:`~geodesic_tda.geometry.spread_sample`), so that its signatures cost about
        what those of every vertex of an ``N``-vertex mesh do (one Dijkstra run over the
        ``n`` vertices per signed vertex). The signed vertices' rows are classified, their
        neighbourhood averages taken over the whole mesh with every vertex holding the row
        of its nearest signed vertex (:func:`~geodesic_tda.geometry.nearest_seed`), and the
        probabilities reach every vertex the same way before the post-processing. None
        signs every vertex. With 9000, a 25k-vertex mesh is signed at about 3200 vertices,
        a 15k-vertex one at 5400.

    Attributes
    ----------
    classes_ : ndarray
    vectorizer_, classifier_ : the fitted clones
    n_features_ : int
    feature_layout_ : FeatureLayout
        The named column groups of a feature row.
    train_vertices_ : list of ndarray
        The vertices sampled from each training mesh.
    part_names_ : tuple of str
        When fit on LabeledMesh inputs (or set by ``geodesic-tda train``): the name of each
        class index.
    region_counts_ : ndarray
        With ``assign_regions`` or ``split_regions``: regions per class.
    exclusive_ : ndarray of bool
        With ``merge_exclusive``: which pairs of classes no training mesh has together.
    renamed_ : list of dict
        Per training mesh, the renaming ``{old label: new label}`` that ``harmonize_names``
        applied before fitting (empty dicts when it is off or renamed nothing).
    branch_counts_, branch_purity_, branch_layout_ : ndarray, float, ndarray
        With ``assign_branches``: branches per class, how pure the training meshes'
        branches are, and :func:`~geodesic_tda.segmentation.branch_layout_model`.
    frame_classes_, frame_reference_, frame_signs_ : ndarray
        With ``align_frame``: the classes, their aligned centroids, each mesh's signs.
    coverage_ : ndarray, shape (2, n_classes)
        The least and the most share of the surface each class may cover on a new mesh:
        its range on the training meshes, each end moved out by the range's width
        (:func:`~geodesic_tda.segmentation.coverage.coverage_ranges`; 0 and 1 for a class
        some training mesh lacks).
    training_rotations_ : ndarray, shape (n_meshes, 3, 3)
        Where ``orient_training`` turned the training meshes: how each one's axes were turned.
    orientation_scores_ : tuple of float
        With ``orient_training="auto"``: the inner cross-validated accuracy with the training
        meshes as given and turned.

    Notes
    -----
    Relabelling steps exchange two probabilities of a row, so ``predict`` is always the
    argmax of ``predict_proba``. ``fit`` and ``predict`` take lists of meshes, so
    ``GridSearchCV`` splits meshes; :meth:`score` is the mean per-mesh vertex accuracy.
    :meth:`save` keeps a fitted segmenter in a file, :func:`geodesic_tda.load_segmenter` reads it.

    Examples
    --------
    >>> from geodesic_tda.datasets import make_humanoid_dataset
    >>> from geodesic_tda.segmentation import VertexSegmenter
    >>> from sklearn.ensemble import ExtraTreesClassifier
    >>> train = make_humanoid_dataset(2, n_vertices=1000, seed=1)
    >>> test = make_humanoid_dataset(3, n_vertices=1000, seed=1)[2]
    >>> seg = VertexSegmenter(classifier=ExtraTreesClassifier(50, random_state=0),
    ...                       train_size=300, random_state=0).fit(train)
    >>> prepared = seg.prepare(test)                  # the stages, one by one
    >>> X = seg.features(prepared)
    >>> P = seg.postprocess(prepared.graph, seg.classify(X))
    >>> bool((seg.classes_[P.argmax(axis=1)] == seg.predict(test)).all())
    True
    >>> bool((seg.predict(test) == test.vertex_labels).mean() > 0.6)
    True
    """

    def __init__(self, vectorizer=None, classifier=None, neighbourhood=(0.016, 0.032), smoothing="vote",
                 smoothing_iter=20, smoothing_strength=0.9, normalize="diameter", train_size=2000,
                 balance=None, diagram_options=None, random_state=None, n_jobs=None, min_island=0.01,
                 distance_profile=20, assign_regions=True, local_shape=True, global_frame=True, mesh_frame=True,
                 face_vote=True, align_frame=False, branches=False, assign_branches=True,
                 branch_layout=0.2, profile_weights="area", smoothing_crease=3.0, max_vertices=None,
                 metric="graph", split_regions=True, split_margin=0.5, merge_exclusive=True,
                 patch_vote=True, patch_angle=20.0, signature_budget=9000, keep_apart=True,
                 harmonize_names=False, orient_training="auto", coverage=True):
        self.vectorizer = vectorizer
        self.classifier = classifier
        self.neighbourhood = neighbourhood
        self.smoothing = smoothing
        self.smoothing_iter = smoothing_iter
        self.smoothing_strength = smoothing_strength
        self.normalize = normalize
        self.train_size = train_size
        self.balance = balance
        self.diagram_options = diagram_options
        self.random_state = random_state
        self.n_jobs = n_jobs
        self.min_island = min_island
        self.distance_profile = distance_profile
        self.assign_regions = assign_regions
        self.local_shape = local_shape
        self.global_frame = global_frame
        self.mesh_frame = mesh_frame
        self.face_vote = face_vote
        self.align_frame = align_frame
        self.branches = branches
        self.assign_branches = assign_branches
        self.branch_layout = branch_layout
        self.profile_weights = profile_weights
        self.smoothing_crease = smoothing_crease
        self.max_vertices = max_vertices
        self.metric = metric
        self.split_regions = split_regions
        self.split_margin = split_margin
        self.merge_exclusive = merge_exclusive
        self.patch_vote = patch_vote
        self.patch_angle = patch_angle
        self.signature_budget = signature_budget
        self.keep_apart = keep_apart
        self.harmonize_names = harmonize_names
        self.orient_training = orient_training
        self.coverage = coverage

    # -- fitting ---------------------------------------------------------------------------
    def fit(self, meshes, labels=None):
        """Train on a sample of the labelled vertices of ``meshes``.

        Parameters
        ----------
        meshes : list of Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
        labels : list of array_like of int, optional
            One label per vertex of each mesh, ``-1`` for vertices not to train on;
            default the ``vertex_labels`` of LabeledMesh inputs, matched across meshes by part
            name (``part_names_``: the first mesh's names, then those others add).

        Returns
        -------
        self
        """
        checks.check_params(self)
        meshes, labels, names = checks.meshes_and_labels(meshes, labels)
        graphs = [as_graph(m, metric=self.metric) for m in meshes]
        labels = [checks.as_label_array(y, g.n_vertices, f"labels[{i}]") for i, (g, y) in enumerate(zip(graphs, labels))]
        if checks.neighbourhood_steps(self.neighbourhood):  # neighbourhood averages need every vertex's row
            self.fit_prepared([self.prepare(g) for g in graphs], labels)
        else:
            rng = as_rng(self.random_state)
            chosen = [checks.sample_rows(self, y, rng, i) for i, y in enumerate(labels)]  # only these are signed
            samples = [(self.prepare(g, idx), y[idx], None) for g, y, idx in zip(graphs, labels, chosen)]
            training.fit_samples(self, samples, rng, chosen, labels)
        if names is not None:
            self.part_names_ = names
        return self

    def fit_prepared(self, prepared, labels):
        """Train on meshes already through :meth:`prepare`, sampled as :meth:`fit` samples.

        Parameters
        ----------
        prepared : list of PreparedMesh
            With ``neighbourhood``, each holding every vertex of its mesh in vertex order.
        labels : list of array_like of int
            One label per row of each (``-1``: not to train on).

        Returns
        -------
        self
        """
        checks.check_params(self)
        if isinstance(prepared, PreparedMesh):
            raise TypeError("prepared must be a list of PreparedMesh, one per mesh; wrap it in a list")
        return training.fit_rows(self, list(prepared), list(labels), "prepared[{}]")

    def fit_signatures(self, signatures, labels, meshes=None):
        """Train on precomputed signatures (:func:`~geodesic_tda.signatures` with this
        segmenter's ``normalize``), sampled as :meth:`fit` samples.

        Parameters
        ----------
        signatures : list of DiagramSet
        labels : list of array_like of int
            One label per diagram (``-1``: not to train on).
        meshes : list of meshes or MeshGraph, optional
            Needed when a feature or a post-processing step reads the mesh (then, with
            ``neighbourhood``, every signature set holds every vertex in vertex order).

        Returns
        -------
        self
        """
        checks.check_params(self)
        if isinstance(signatures, DiagramSet):
            raise TypeError("signatures must be a list of DiagramSet, one per mesh; wrap it in a list")
        signatures, labels = list(signatures), list(labels)
        if not signatures or len(signatures) != len(labels):
            raise ValueError(f"got {len(signatures)} signature sets and {len(labels)} label arrays")
        why = checks.needs_mesh(self) or ("assign_regions=True counts part regions on each mesh" if self.assign_regions
                                    else "assign_branches=True counts the parts of each mesh's branches"
                                    if self.assign_branches else "")
        if why:
            if meshes is None:
                raise ValueError(
                    f"{why}: pass the meshes (fit_signatures(signatures, labels, meshes)), or set "
                    "neighbourhood=(), distance_profile=0, local_shape=False, global_frame=False, "
                    "mesh_frame=False, branches=False, assign_regions=False and assign_branches=False"
                )
            meshes = list(meshes)
            if len(meshes) != len(signatures):
                raise ValueError(f"got {len(signatures)} signature sets and {len(meshes)} meshes")
        for i, ds in enumerate(signatures):
            checks.check_signatures(self, ds, f"signatures[{i}]")
        # the per-vertex columns are computed later, of the sampled rows only where that suffices
        prepared = [PreparedMesh(as_graph(meshes[i], metric=self.metric) if why else None, ds)
                    for i, ds in enumerate(signatures)]
        return training.fit_rows(self, prepared, labels, "signatures[{}]")

    # -- the stages ------------------------------------------------------------------------
    def prepare(self, mesh, basepoints=None, *, n_threads=None) -> PreparedMesh:
        """Stage 1: the normalized signatures of ``basepoints`` (default every vertex) of
        ``mesh`` and their per-vertex columns, the distance profiles read off the
        signatures' own Dijkstra runs. When ``basepoints`` is None: with ``max_vertices``,
        a mesh with more vertices is prepared on a quadric-decimated copy of that many
        (every vertex of it); otherwise, with ``signature_budget``, a mesh with more
        vertices is prepared at a spread sample of :func:`signed_count` of them. The
        prepared mesh keeps the row of each vertex (``vertex_map``) in both cases."""
        checks.check_params(self)
        graph = as_graph(mesh, metric=self.metric)
        if basepoints is None and self.max_vertices is not None and graph.n_vertices > self.max_vertices:
            dec = decimate(graph.mesh, int(self.max_vertices))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", SeveralComponentsWarning)
                small = self._prepare(MeshGraph(dec.mesh, metric=self.metric), None, n_threads)
            return dataclasses.replace(small, source=graph, vertex_map=dec.vertex_map)
        k = signed_count(graph.n_vertices, self.signature_budget)
        if basepoints is None and k < graph.n_vertices:
            signed = spread_sample(graph, k)
            sample = self._prepare(graph, signed, n_threads)
            return dataclasses.replace(sample, vertex_map=nearest_seed(graph, signed))
        return self._prepare(graph, basepoints, n_threads)

    def _prepare(self, graph, basepoints, n_threads) -> PreparedMesh:
        opts = checks.engine_options(self)
        if n_threads is not None:
            opts["n_threads"] = as_n_threads(n_threads)
        scale = mesh_scale(graph, self.normalize)
        if self.distance_profile:
            ds, profile = graph.diagrams_and_profiles(
                basepoints, self.distance_profile,
                weights=features.profile_weight_values(graph, self.profile_weights), **opts)
            profile = profile / scale
        else:
            ds, profile = graph.diagrams(basepoints, **opts), None
        ds = normalized(ds, scale, self.normalize)
        return PreparedMesh(graph, ds, *self._columns(graph, ds.basepoints, scale, profile, opts["n_threads"]))

    def prepare_params(self) -> dict:
        """The parameters :meth:`prepare` depends on, JSON-ready: two segmenters with equal
        ``prepare_params()`` prepare every mesh identically (a cache key for prepared meshes)."""
        checks.check_params(self)
        opts = {k: v for k, v in checks.engine_options(self).items() if k != "n_threads"}
        return {"normalize": self.normalize, "diagram_options": dict(sorted(opts.items())),
                "distance_profile": int(self.distance_profile), "profile_weights": self.profile_weights,
                "local_shape": bool(self.local_shape), "global_frame": bool(self.global_frame),
                "mesh_frame": bool(self.mesh_frame),
                "branches": bool(self.branches),
                "max_vertices": None if self.max_vertices is None else int(self.max_vertices),
                "metric": self.metric,
                **({} if self.signature_budget is None else {"signature_budget": int(self.signature_budget)})}

    def prepare_signatures(self, signatures, mesh=None) -> PreparedMesh:
        """Stage 1 from precomputed normalized signatures: their per-vertex columns (the
        distance profiles in a Dijkstra run of their own) on ``mesh``, which is needed when
        a feature reads the mesh."""
        checks.check_signatures(self, signatures, "signatures")
        why = checks.needs_mesh(self)
        if mesh is None:
            if why:
                raise ValueError(f"{why}: pass the mesh, predict_proba_signatures(signatures, mesh)")
            return PreparedMesh(None, signatures)
        graph = as_graph(mesh, metric=self.metric)
        if not checks.has_columns(self):
            return PreparedMesh(graph, signatures)
        scale = signatures.metadata.get("scale")
        scale = mesh_scale(graph, self.normalize) if scale is None else scale
        n_threads = checks.engine_options(self)["n_threads"]
        profile = None
        if self.distance_profile:
            profile = graph.distance_profile(signatures.basepoints, self.distance_profile, n_threads=n_threads,
                                             weights=features.profile_weight_values(graph, self.profile_weights))
            profile = profile / scale
        return PreparedMesh(graph, signatures, *self._columns(graph, signatures.basepoints, scale, profile, n_threads))

    def _columns(self, graph, basepoints, scale, profile, n_threads):
        return features.vertex_columns(graph, basepoints, scale, profile=profile, local_shape=self.local_shape,
                                       global_frame=self.global_frame, mesh_frame=self.mesh_frame,
                                       branches=self.branches, normalize=self.normalize, n_threads=n_threads)

    def vectors(self, prepared) -> np.ndarray:
        """Stage 2a: the vectorized signatures beside their per-vertex columns, a row per basepoint."""
        check_is_fitted(self, "vectorizer_")
        X = np.asarray(self.vectorizer_.transform(prepared.signatures), dtype=np.float64)
        if not checks.has_columns(self):
            return X
        if prepared.columns is None:
            raise ValueError(f"{checks.needs_mesh(self)}: prepare the mesh with its graph (prepare_signatures(signatures, mesh))")
        return np.hstack([X, prepared.columns])

    def averaging(self, prepared):
        """Stage 2b: the function ``X -> [X, averages of X over each neighbourhood]`` on the
        prepared mesh's graph (the identity without ``neighbourhood``), set up once; heat
        radii are in the signatures' scale when they were divided by the diameter."""
        steps = checks.neighbourhood_steps(self.neighbourhood)
        if not steps:
            return lambda X: X
        graph = prepared.graph
        if graph is None:
            raise ValueError(f"neighbourhood={steps!r} averages features over each mesh: prepare it with its graph")
        if prepared.sampled:  # over the whole mesh, each vertex holding its nearest signed vertex's row
            whole = self.averaging(dataclasses.replace(prepared, vertex_map=None, operators=prepared.operators))
            rows, signed = prepared.vertex_map, prepared.basepoints
            return lambda X: features.sampled_averages(whole, X, rows, signed)
        if isinstance(steps[0], float):
            scale = prepared.signatures.metadata.get("scale") if self.normalize == "diameter" else None
            key = ("heat", steps, scale)
            if key not in prepared.operators:  # factorized once per prepared mesh
                prepared.operators[key] = laplacian.heat_operator(graph, steps, scale)
            return prepared.operators[key]
        return lambda X: laplacian.neighbourhood_features(graph, X, steps)

    def features(self, prepared) -> np.ndarray:
        """Stage 2: the feature rows (:meth:`vectors` with their :meth:`averaging`), laid out
        as ``feature_layout_``, read-only; with ``neighbourhood`` the prepared mesh must hold
        every vertex. The prepared mesh keeps the last rows with the fitted vectorizer they
        came from, so segmenters whose vectorizer ends up in the same state (a frozen
        vectorizer, ``sklearn.frozen.FrozenEstimator``, fit across folds) compute them once."""
        if checks.neighbourhood_steps(self.neighbourhood):
            checks.check_complete(prepared, "signatures")
        key = ("features", checks.state_digest(self.vectorizer_), checks.neighbourhood_steps(self.neighbourhood))
        last = prepared.operators.get("features")
        if last is not None and key[1] is not None and last[0] == key:
            return last[1]  # the same fitted vectorizer on this prepared mesh: the same rows
        X = self.averaging(prepared)(self.vectors(prepared))
        X.flags.writeable = False
        prepared.operators["features"] = (key, X)  # one slot: a refitted vectorizer replaces it
        return X

    def classify(self, X) -> np.ndarray:
        """Stage 3: the classifier's probabilities of feature rows ``X``, columns in the order
        of ``classes_`` (with ``align_frame``, after orienting the frame axes of ``X``)."""
        check_is_fitted(self, "classifier_")
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != self.n_features_:
            raise ValueError(f"X must have {self.n_features_} features per row (the classifier's), got shape {X.shape}")
        P = np.asarray(self.classifier_.predict_proba(X), dtype=np.float64)
        if self.align_frame and len(X):
            ref = self.frame_reference_[np.searchsorted(self.frame_classes_, self.classes_)]
            P = alignment.aligned_probabilities(self.classifier_.predict_proba, X, P,
                                                alignment.frame_columns(self.feature_layout_), ref)
        return P

    def postprocess(self, mesh, proba) -> np.ndarray:
        """Stage 4: the classifier's probabilities of every vertex of ``mesh`` post-processed:
        where :meth:`acting_steps` says so, each part biased into the share of the surface it
        covers on the training meshes, classes no training mesh has together folded into
        one, one label per branch mixed in, smoothed, then small islands, region splits, whole
        regions, detached branch parts, the face vote and the sharp-edged patches relabelled,
        each relabelling by swapping two probabilities of a row."""
        check_is_fitted(self, "classifier_")
        graph = as_graph(mesh, metric=self.metric)
        P = as_proba(proba, graph.n_vertices, self.classes_.size)
        steps = self.acting_steps()
        if "coverage" in steps:  # each part within the share of the surface it has in training
            P = coverage.fit_coverage(P, graph.mesh.vertex_areas(), self.coverage_)
        if "exclusive" in steps:  # one name per part, as on each training mesh
            P = relabel.merge_exclusive(P, self.exclusive_)
        if "branches" in steps:  # each branch's assigned label becomes its argmax before smoothing
            lab, branch, own = assignment.branch_assignment(
                graph, P, self.branch_counts_, self.branch_layout_, self.branch_layout,
                assignment.BRANCH_PENALTY, assignment.BRANCH_PERSISTENCE)
            P = 0.5 * P
            P[np.arange(len(P)), lab] += 0.5
        Q = smoothing.smooth_probabilities(graph, P, method=checks.smoothing_method(self), n_iter=self.smoothing_iter,
                                           strength=self.smoothing_strength, crease=self.smoothing_crease)
        relabels = {
            "islands": lambda lab: relabel.remove_islands(graph, lab, self.min_island),
            "split": lambda lab: relabel.split_regions(graph, Q, self.region_counts_, max_margin=self.split_margin),
            "regions": lambda lab: relabel.assign_regions(graph, Q, self.region_counts_),
            "detached branch parts": lambda lab: relabel.attach_branch_parts(graph, lab, branch, own),
            "face vote": lambda lab: relabel.face_vote(graph, Q),
            "patches": lambda lab: relabel.patch_vote(graph, lab, angle=self.patch_angle),
        }
        for name in steps:
            if name not in relabels:
                continue
            old = Q.argmax(axis=1)
            new = relabels[name](old)
            if self.keep_apart and name in ("face vote", "patches"):
                new = relabel.keep_apart(graph, old, new)
            rows = np.flatnonzero(new != old)
            a, b = Q[rows, old[rows]], Q[rows, new[rows]]
            Q[rows, old[rows]], Q[rows, new[rows]] = b, a
        return Q

    def acting_steps(self) -> list:
        """The post-processing steps that act, in order, from ``"coverage"``, ``"exclusive"``, ``"branches"``, ``"smooth"``,
        ``"islands"``, ``"split"``, ``"regions"``, ``"detached branch parts"``, ``"face vote"``,
        ``"patches"`` (the branch steps only where the training meshes' branches are pure enough)."""
        check_is_fitted(self, "classifier_")
        branches = bool(self.assign_branches and self.branch_purity_ >= assignment.BRANCH_PURITY)
        exclusive = bool(self.merge_exclusive and self.exclusive_.any())
        covers = bool(self.coverage and ((self.coverage_[0] > 0) | (self.coverage_[1] < 1)).any())
        return ((["coverage"] if covers else []) + (["exclusive"] if exclusive else []) + (["branches"] if branches else []) + ["smooth"] + (["islands"] if self.min_island else [])
                + (["split"] if self.split_regions else []) + (["regions"] if self.assign_regions else [])
                + (["detached branch parts"] if branches else [])
                + (["face vote"] if self.face_vote else []) + (["patches"] if self.patch_vote else []))

    # -- prediction ------------------------------------------------------------------------
    def predict_proba(self, mesh):
        """Post-processed class probabilities of every vertex, ``(n_vertices, n_classes)``;
        a list of meshes gives a list of arrays."""
        check_is_fitted(self, "classifier_")
        if isinstance(mesh, list):
            return [self.predict_proba(m) for m in mesh]
        return self.predict_proba_prepared(self.prepare(mesh))

    def classify_prepared(self, prepared) -> np.ndarray:
        """The classifier's probabilities of a prepared mesh's rows (:meth:`features`, then
        :meth:`classify`); of a decimated copy, brought to every vertex of the mesh itself
        through its vertex map."""
        P = self.classify(self.features(prepared))
        return P if prepared.vertex_map is None else P[prepared.vertex_map]

    def predict_proba_prepared(self, prepared):
        """Class probabilities of a prepared mesh: :meth:`classify_prepared`, then, when any
        post-processing is on, :meth:`postprocess` over the mesh (which needs every vertex)."""
        P = self.classify_prepared(prepared)
        if prepared.graph is None or not self._postprocessing():
            return P
        if not prepared.covers_mesh:
            raise ValueError("smoothing and island removal need the signatures of every vertex, in vertex "
                             "order (or smoothing='none', min_island=0)")
        return self.postprocess(prepared.mesh_graph, P)

    def predict_proba_signatures(self, signatures, mesh=None):
        """Class probabilities from precomputed signatures of one mesh; post-processed when
        ``mesh`` is given (then ``signatures`` holds every vertex, in vertex order)."""
        check_is_fitted(self, "classifier_")
        return self.predict_proba_prepared(self.prepare_signatures(signatures, mesh))

    def predict(self, mesh):
        """Part label of every vertex (a list of arrays for a list of meshes)."""
        P = self.predict_proba(mesh)
        if isinstance(P, list):
            return [self.classes_[p.argmax(axis=1)] for p in P]
        return self.classes_[P.argmax(axis=1)]

    def predict_signatures(self, signatures, mesh=None):
        """Labels from precomputed signatures (see :meth:`predict_proba_signatures`)."""
        return self.classes_[self.predict_proba_signatures(signatures, mesh).argmax(axis=1)]

    def score(self, meshes, labels=None, sample_weight=None):
        """Mean over ``meshes`` of the per-vertex accuracy (vertices labelled ``-1`` ignored)."""
        meshes, labels, _ = checks.meshes_and_labels(meshes, labels)
        scores = []
        for i, (m, y) in enumerate(zip(meshes, labels)):
            pred = self.predict(m)
            y = checks.as_label_array(y, pred.size, f"labels[{i}]")
            keep = y >= 0
            scores.append(float((pred[keep] == y[keep]).mean()) if keep.any() else np.nan)
        return float(np.nanmean(scores))

    def save(self, path):
        """Write the fitted segmenter to the model file ``path``, atomically; read it back with
        :func:`geodesic_tda.load_segmenter` (:mod:`.persist` has the format). Returns the path."""
        from .persist import save_segmenter

        return save_segmenter(self, path)

    def _postprocessing(self) -> bool:
        return bool(checks.smoothing_method(self) != "none" or self.min_island or self.assign_regions or self.face_vote
                    or self.split_regions or self.merge_exclusive or self.patch_vote
                    or self.assign_branches)
