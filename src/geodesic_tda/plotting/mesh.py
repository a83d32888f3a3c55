"""Meshes as shaded surfaces, coloured by per-vertex or per-face values or by part labels.

Everything is drawn with matplotlib's object API (``matplotlib.figure.Figure``,
no ``pyplot``, no global backend change), so it runs headless.

* :func:`plot_mesh` draws a triangle mesh as a shaded surface (Lambert shading
  from the face normals), coloured by per-vertex or per-face ``values``
  (with a colour bar) or part ``labels`` (distinct colours, with a legend of
  part names), from a default view chosen from the shape's principal axes.
* :func:`plot_truth_and_prediction` puts true and predicted parts side by side.
* :func:`label_colors` is the palette of part labels.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._validation import describe as _describe
from ..mesh import as_mesh

__all__ = ["plot_mesh", "plot_both_sides", "plot_truth_and_prediction", "label_colors"]

# light grey for unlabelled faces and for values that are not finite (unreachable vertices)
_MISSING = (0.78, 0.78, 0.78)
# fraction of the light that reaches a face seen edge-on
_AMBIENT = 0.35

# -- colours ------------------------------------------------------------------------------------


def label_colors(n_labels: int) -> np.ndarray:
    """``(n_labels, 3)`` RGB colours, distinct for the labels of one picture.

    Up to 10 labels get matplotlib's ``tab10`` palette, up to 20 ``tab20``
    (pairs reordered so neighbouring labels differ most), beyond that evenly
    spaced hues.

    Examples
    --------
    >>> from geodesic_tda.plotting import label_colors
    >>> label_colors(8).shape
    (8, 3)
    """
    from matplotlib import colormaps

    if isinstance(n_labels, bool) or not isinstance(n_labels, numbers.Integral) or n_labels < 0:
        raise ValueError(f"n_labels must be an int >= 0, got {_describe(n_labels)}")
    n = int(n_labels)
    if n <= 10:
        return np.asarray(colormaps["tab10"].colors)[:n, :3]
    if n <= 20:
        c = np.asarray(colormaps["tab20"].colors)[:, :3]
        return np.concatenate([c[0::2], c[1::2]])[:n]
    hsv = np.stack([np.arange(n) / n, np.full(n, 0.65), np.where(np.arange(n) % 2, 0.7, 0.95)], axis=1)
    from matplotlib.colors import hsv_to_rgb

    return hsv_to_rgb(hsv)


# -- mesh -------------------------------------------------------------------------------------


def _per_face(arr: np.ndarray, n_vertices: int, n_faces: int, faces: np.ndarray, name: str, kind: str):
    """Return ``(face_array, per_vertex)`` from an array of length n_vertices or n_faces."""
    if arr.ndim != 1 or arr.shape[0] not in (n_vertices, n_faces):
        raise ValueError(
            f"{name} must be a 1-D array with one {kind} per vertex ({n_vertices}) or per face "
            f"({n_faces}), got {_describe(arr)}"
        )
    if arr.shape[0] == n_vertices:
        return arr[faces], True
    return arr, False


def _face_labels(labels: Any, mesh, name: str = "labels") -> np.ndarray:
    arr = np.asarray(labels)
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        if np.issubdtype(arr.dtype, np.floating) and arr.size and np.all(np.isfinite(arr)) and np.array_equal(arr, np.round(arr)):
            arr = arr.astype(np.int64)
        else:
            raise TypeError(f"{name} must be integer label indices (-1 for unlabelled), got {_describe(arr)}")
    arr = arr.astype(np.int64, copy=False)
    if arr.size and arr.min() < -1:
        raise ValueError(f"{name} must be >= -1 (-1 means unlabelled), got {int(arr.min())}")
    at, per_vertex = _per_face(arr, mesh.n_vertices, mesh.n_faces, mesh.faces, name, "label")
    if not per_vertex:
        return at
    # per-vertex labels: a face takes the label two or three of its vertices share,
    # else the label of its first vertex
    a, b, c = at[:, 0], at[:, 1], at[:, 2]
    return np.where((b == c) & (a != b), b, a)


def _face_values(values: Any, mesh) -> np.ndarray:
    arr = np.asarray(values)
    if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)) or arr.dtype == np.bool_:
        raise TypeError(f"values must be real numbers, got {_describe(arr)}")
    arr = arr.astype(np.float64, copy=False)
    at, per_vertex = _per_face(arr, mesh.n_vertices, mesh.n_faces, mesh.faces, "values", "value")
    if per_vertex:
        with np.errstate(invalid="ignore"):
            at = at.mean(axis=1)  # a face touching an unreachable vertex becomes non-finite
    return at


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


def _auto_frame(vertices: np.ndarray) -> np.ndarray:
    """Rows ``right, depth, up``: an orthonormal display frame for the default view.

    The camera looks along the thinnest principal axis (from its positive
    side, i.e. the side its largest coordinate points to), so the picture shows
    the shape's broadest silhouette. Up is the ``z`` axis when it is not close
    to the viewing direction (standing figures), else the longest principal axis.
    """
    centred = vertices - vertices.mean(axis=0)
    if centred.shape[0] >= 3 and np.any(centred):
        _, _, vt = np.linalg.svd(centred, full_matrices=False)
        axes = vt  # rows: longest, middle, thinnest
    else:
        axes = np.eye(3)
    if axes.shape[0] < 3:
        axes = np.eye(3)

    def positive(v):
        return v if v[np.argmax(np.abs(v))] > 0 else -v

    toward = positive(axes[2])  # from the shape toward the camera
    depth = -toward  # pointing away from the camera
    z = np.array([0.0, 0.0, 1.0])
    if abs(z @ toward) < 0.7:  # standing: z up
        up = _unit(z - (z @ toward) * toward)
        right = np.cross(depth, up)
    else:  # seen from above: the longest axis across the picture
        right = positive(axes[0])
        right = _unit(right - (right @ toward) * toward)
        up = np.cross(right, depth)
    return np.stack([right, depth, up])


def _as_view(view: Any):
    if view is None or (isinstance(view, str) and view == "front"):
        return None
    if isinstance(view, str) and view == "back":
        return "back"
    if (
        isinstance(view, Sequence)
        and not isinstance(view, str)
        and len(view) == 2
        and all(isinstance(x, numbers.Real) and not isinstance(x, bool) and np.isfinite(x) for x in view)
    ):
        return float(view[0]), float(view[1])
    raise ValueError(
        "view must be None or 'front' (automatic), 'back' (automatic, from the other side) or "
        f"(elevation, azimuth) in degrees, got {_describe(view)}"
    )


def _camera(elev: float, azim: float) -> np.ndarray:
    e, a = np.radians(elev), np.radians(azim)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def _prepare(m, values, labels, part_names, cmap: str, elev_azim):
    """Everything :func:`plot_mesh` draws: the display coordinates of the vertices,
    the triangles and their shaded RGB colours in face order (matplotlib reorders
    them by depth when drawing), the camera angles, legend entries and colour scale."""
    from matplotlib import colormaps

    # colours per face
    nf = m.n_faces
    legend_items: list[tuple[str, Any]] = []
    scalar = None
    if labels is not None:
        fl = _face_labels(labels, m)
        top = int(fl.max()) + 1 if fl.size else 0
        if part_names is not None and top > len(part_names):
            raise ValueError(
                f"labels go up to {top - 1} but part_names has {len(part_names)} names"
            )
        n_labels = len(part_names) if part_names is not None else top
        palette = label_colors(max(n_labels, 1))
        colours = np.where((fl >= 0)[:, None], palette[np.clip(fl, 0, None)], _MISSING)
        present = np.unique(fl[fl >= 0])
        for lab in present:
            name = part_names[lab] if part_names is not None else f"part {lab}"
            legend_items.append((name, palette[lab]))
        if np.any(fl < 0):
            legend_items.append(("unlabelled", _MISSING))
    elif values is not None:
        fv = _face_values(values, m)
        finite = np.isfinite(fv)
        given = np.asarray(values, dtype=np.float64)
        given = given[np.isfinite(given)]  # the colour scale spans the values given, not the face means
        lo, hi = (float(given.min()), float(given.max())) if given.size else (0.0, 1.0)
        if hi <= lo:
            hi = lo + 1.0
        from matplotlib.colors import Normalize

        norm = Normalize(lo, hi)
        colours = np.where(finite[:, None], colormaps[cmap](norm(np.where(finite, fv, lo)))[:, :3], _MISSING)
        scalar = (norm, colormaps[cmap])
    else:
        colours = np.tile(np.array([0.72, 0.76, 0.84]), (nf, 1))

    # display coordinates and camera
    if elev_azim is None or elev_azim == "back":
        frame = _auto_frame(m.vertices)
        if elev_azim == "back":  # half a turn about the up axis: the camera on the other side
            frame = frame * np.array([[-1.0], [-1.0], [1.0]])
        pts = (m.vertices - m.vertices.mean(axis=0)) @ frame.T
        elev, azim = 12.0, -90.0 + 25.0  # azimuth -90 looks along +y (the depth axis)
    else:
        pts = m.vertices
        elev, azim = elev_azim
    camera = _camera(elev, azim)

    # Lambert shading, two-sided (face orientations of real meshes are not always consistent)
    tri = pts[m.faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, lengths, out=np.zeros_like(normals), where=lengths > 0)
    up = np.array([0.0, 0.0, 1.0])
    side = _unit(np.cross(camera, up)) if abs(camera @ up) < 0.99 else np.array([1.0, 0.0, 0.0])
    light = _unit(camera + 0.5 * up - 0.35 * side)  # from the camera, a little above and to one side
    shade = _AMBIENT + (1.0 - _AMBIENT) * np.abs(normals @ light)
    rgb = np.clip(colours * shade[:, None], 0.0, 1.0)

    return pts, tri, rgb, elev, azim, legend_items, scalar


def plot_mesh(
    mesh: Any,
    values: Any = None,
    labels: Any = None,
    basepoint: Any = None,
    part_names: Sequence[str] | None = None,
    ax=None,
    view: Any = None,
    title: str | None = None,
    *,
    cmap: str = "viridis",
    colorbar_label: str | None = None,
    legend: bool = True,
    figsize: tuple[float, float] = (6.0, 6.0),
):
    """Draw a triangle mesh as a shaded surface, coloured by values or part labels.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, trimesh.Trimesh, (vertices, faces) or path
    values : array_like of float, optional
        One value per vertex (a face shows the mean of its three) or per face,
        mapped through ``cmap`` with a colour bar. Non-finite values (e.g. the
        distance to an unreachable vertex) are drawn light grey.
    labels : array_like of int, optional
        One part label per vertex (a face takes the label most of its vertices
        have) or per face; ``-1`` is unlabelled (light grey). Each label gets a
        distinct colour (:func:`label_colors`) and the legend lists the parts
        present. Not together with ``values``.
    basepoint : int, optional
        A vertex to mark (drawn on top of the surface).
    part_names : sequence of str, optional
        The legend's name for each label; by default ``mesh.part_names`` when
        the mesh has them (a :class:`~geodesic_tda.datasets.LabeledMesh`),
        else ``"part 0"``, ``"part 1"``...
    ax : matplotlib 3-D Axes, optional
        Where to draw; by default a new ``Figure`` with one 3-D axes.
    view : None, "front", "back" or (elevation, azimuth) in degrees, optional
        By default (None or ``"front"``) the camera looks along the thinnest
        principal axis of the shape, slightly from above and aside, with ``z``
        up unless ``z`` is the viewing direction (then the longest axis runs
        across the picture); ``"back"`` is that view from the other side (half
        a turn about the up axis). A pair: matplotlib's camera angles in the
        mesh's own coordinates (``z`` up).
    title : str, optional
    cmap : str, default "viridis"
        Colour map for ``values``.
    colorbar_label : str, optional
        Label of the colour bar.
    legend : bool, default True
        Draw the legend (part names, basepoint).
    figsize : (float, float), default (6, 6)
        Size of the new figure when ``ax`` is None.

    Returns
    -------
    matplotlib.axes.Axes
        The 3-D axes (``ax.figure`` is the figure to save with :func:`save_figure`).

    Examples
    --------
    >>> import trimesh
    >>> from geodesic_tda.plotting import plot_mesh
    >>> sphere = trimesh.creation.icosphere(subdivisions=2)
    >>> ax = plot_mesh(sphere, values=sphere.vertices[:, 2], basepoint=0, title="height")
    >>> ax.get_title()
    'height'
    """
    m = as_mesh(mesh)
    if values is not None and labels is not None:
        raise ValueError("give values or labels, not both: a face has one colour")
    if part_names is None:
        part_names = getattr(mesh, "part_names", None)
    if part_names is not None:
        if isinstance(part_names, str) or not isinstance(part_names, Sequence):
            raise TypeError(f"part_names must be a sequence of str, got {_describe(part_names)}")
        part_names = [str(p) for p in part_names]
    elev_azim = _as_view(view)
    if basepoint is not None:
        if isinstance(basepoint, bool) or not isinstance(basepoint, numbers.Integral):
            raise TypeError(f"basepoint must be a vertex index (int), got {_describe(basepoint)}")
        if not 0 <= int(basepoint) < m.n_vertices:
            raise IndexError(
                f"basepoint must be in 0..{m.n_vertices - 1} (the mesh has {m.n_vertices} vertices), "
                f"got {int(basepoint)}"
            )
    if not isinstance(cmap, str):
        raise TypeError(f"cmap must be the name of a matplotlib colour map, got {_describe(cmap)}")
    from matplotlib import colormaps

    if cmap not in colormaps:
        raise ValueError(f"cmap must be the name of a matplotlib colour map such as 'viridis', got {cmap!r}")

    pts, tri, rgb, elev, azim, legend_items, scalar = _prepare(m, values, labels, part_names, cmap, elev_azim)
    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize)
        ax = fig.add_subplot(projection="3d")
        fig.subplots_adjust(left=0, right=1, bottom=0, top=0.95 if title else 1)
    elif getattr(ax, "name", None) != "3d":
        raise TypeError(f"ax must be a 3-D matplotlib Axes (projection='3d'), got {type(ax).__name__}")
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    # edges in the face colour hide the hairline seams between antialiased triangles
    coll = Poly3DCollection(tri, facecolors=rgb, edgecolors=rgb, linewidths=0.2)
    ax.add_collection3d(coll)
    ax.computed_zorder = False  # the basepoint marker is drawn after (above) the surface
    lo_b, hi_b = pts.min(axis=0), pts.max(axis=0)
    centre, half = (lo_b + hi_b) / 2, (hi_b - lo_b) / 2
    half = np.maximum(half, 1e-3 * max(float(half.max()), 1e-12))
    ax.set_xlim(centre[0] - half[0], centre[0] + half[0])
    ax.set_ylim(centre[1] - half[1], centre[1] + half[1])
    ax.set_zlim(centre[2] - half[2], centre[2] + half[2])
    ax.set_box_aspect(tuple(half), zoom=1.0)
    ax.set_proj_type("ortho")
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()

    if basepoint is not None:
        p = pts[int(basepoint)]
        ax.scatter([p[0]], [p[1]], [p[2]], s=90, c="red", edgecolors="white", linewidths=1.5,
                   marker="o", depthshade=False, zorder=10)
        legend_items.append((f"basepoint {int(basepoint)}", "marker"))
    if legend_items and legend:
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch

        handles = [
            Line2D([], [], ls="", marker="o", markersize=9, markerfacecolor="red", markeredgecolor="white",
                   label=name)
            if isinstance(colour, str) and colour == "marker"
            else Patch(facecolor=colour, edgecolor="0.3", label=name)
            for name, colour in legend_items
        ]
        ax.legend(handles=handles, loc="upper left", fontsize=9, frameon=True, framealpha=0.85,
                  borderaxespad=0.3)
    if scalar is not None:
        from matplotlib.cm import ScalarMappable

        sm = ScalarMappable(norm=scalar[0], cmap=scalar[1])
        cax = ax.inset_axes((0.93, 0.2, 0.025, 0.6))  # inside the axes: nothing falls off the figure
        cb = ax.figure.colorbar(sm, cax=cax)
        cax.yaxis.set_ticks_position("left")
        cax.yaxis.set_label_position("left")
        if colorbar_label:
            cb.set_label(colorbar_label)
    if title:
        ax.set_title(title)
    return ax


def plot_both_sides(mesh: Any, labels: Any, part_names: Sequence[str] | None = None, title: str | None = None):
    """A figure of one labelling seen from the front (left, with the legend) and from the
    other side (right, ``view="back"`` of :func:`plot_mesh`), so no part is hidden behind
    the shape; :func:`plot_truth_and_prediction` puts two labellings side by side.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, trimesh.Trimesh, (vertices, faces) or path
    labels : array_like of int
        Part labels per vertex or per face, as in :func:`plot_mesh`.
    part_names : sequence of str, optional
        The legend's name for each label (as in :func:`plot_mesh`).
    title : str, optional
        Title of the left panel (the right one is "from the other side").

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from trimesh.creation import box
    >>> from geodesic_tda.plotting import plot_both_sides
    >>> cube = box()
    >>> fig = plot_both_sides(cube, (cube.vertices[:, 0] > 0).astype(int), ["left", "right"], "cube")
    >>> len(fig.axes), fig.axes[1].get_title()
    (2, 'from the other side')
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.0, 5.5))
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.92, wspace=0)
    for k, view in enumerate(("front", "back")):
        plot_mesh(mesh, labels=labels, part_names=part_names, view=view, legend=k == 0,
                  ax=fig.add_subplot(1, 2, k + 1, projection="3d"),
                  title=title if k == 0 else "from the other side")
    return fig


def plot_truth_and_prediction(
    mesh: Any,
    truth: Any,
    predicted: Any,
    part_names: Sequence[str] | None = None,
    title: str | None = None,
    *,
    both_sides: bool = False,
):
    """A figure of the true parts (left, with the legend) beside the predicted ones (right,
    with a legend of its own when it shows a part the truth does not have); with
    ``both_sides``, a second row shows both from the other side (``view="back"`` of
    :func:`plot_mesh`), so no part is hidden behind the shape.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, trimesh.Trimesh, (vertices, faces) or path
    truth, predicted : array_like of int
        Part labels per vertex or per face, as in :func:`plot_mesh`; both are
        coloured alike.
    part_names : sequence of str, optional
        The legend's name for each label (as in :func:`plot_mesh`).
    title : str, optional
        Title of the right panel (the left one is "true parts").
    both_sides : bool, default False
        Add the row seen from the other side.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import trimesh
    >>> from geodesic_tda.plotting import plot_truth_and_prediction
    >>> sphere = trimesh.creation.icosphere(subdivisions=1)
    >>> up = (sphere.vertices[:, 2] > 0).astype(int)
    >>> fig = plot_truth_and_prediction(sphere, up, 1 - up, ["south", "north"], title="flipped")
    >>> [ax.get_title() for ax in fig.axes]
    ['true parts', 'flipped']
    """
    from matplotlib.figure import Figure

    if not isinstance(both_sides, (bool, np.bool_)):
        raise TypeError(f"both_sides must be True or False, got {_describe(both_sides)}")
    rows = 2 if both_sides else 1
    fig = Figure(figsize=(10.0, 5.5 * rows))
    fig.subplots_adjust(left=0, right=1, bottom=0, top=1 - 0.08 / rows, wspace=0, hspace=0.08)
    # the right panel has a legend too where it shows a part the truth does not have
    m = as_mesh(mesh)
    unseen = np.setdiff1d(_face_labels(predicted, m), _face_labels(truth, m))
    for row, view in enumerate(("front", "back")[:rows]):
        left = fig.add_subplot(rows, 2, 2 * row + 1, projection="3d")
        right = fig.add_subplot(rows, 2, 2 * row + 2, projection="3d")
        back = " (from the other side)" if row else ""
        plot_mesh(mesh, labels=truth, part_names=part_names, ax=left, view=view, title="true parts" + back,
                  legend=row == 0)
        plot_mesh(mesh, labels=predicted, part_names=part_names, ax=right, view=view,
                  legend=row == 0 and bool((unseen >= 0).any()),
                  title=title if row == 0 else "predicted parts" + back)
    return fig
