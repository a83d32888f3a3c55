"""An interactive page of a labelled mesh that a person can turn around: one
self-contained HTML file (plotly's ``Mesh3d``, its script embedded, so it works
offline), the labelled mesh beside the truth when given, with the part legend.

plotly is an optional dependency: ``pip install "geodesic-tda[html]"``.

* :func:`plot_interactive` returns the page as text;
* :func:`save_html` writes it atomically.
"""

from __future__ import annotations

import html
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._io import atomic_write
from .._validation import describe as _describe
from ..datasets import vertex_to_face_labels
from ..mesh import Mesh, as_mesh
from .mesh import label_colors

__all__ = ["plot_interactive", "save_html"]

# light grey for unlabelled faces (as plot_mesh draws them), and the surface without labels
_MISSING = (0.78, 0.78, 0.78)
_PLAIN = (0.72, 0.76, 0.84)
_DIV_ID = "geodesic-tda-mesh"


def _plotly():
    try:
        import plotly
        import plotly.graph_objects as go
        from plotly.subplots import make_subplots
    except ImportError as exc:
        raise ImportError(
            'the interactive HTML view needs plotly: pip install "geodesic-tda[html]" '
            '(or pip install "plotly>=5")'
        ) from exc
    major = int(str(plotly.__version__).split(".")[0])
    if major < 5:
        raise ImportError(
            f'the interactive HTML view needs plotly >= 5, found {plotly.__version__}: '
            'pip install -U "geodesic-tda[html]"'
        )
    return go, make_subplots


def _face_labels(labels: Any, m: Mesh, name: str) -> np.ndarray:
    """Per-face labels from per-vertex (majority of each face's vertices) or per-face labels."""
    if isinstance(labels, (str, bytes)):
        raise TypeError(f"{name} must be an array of integer labels, got {_describe(labels)}")
    arr = np.asarray(labels)
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"{name} must be integer part labels, got {_describe(arr)}")
    if arr.ndim != 1 or arr.shape[0] not in (m.n_vertices, m.n_faces):
        raise ValueError(
            f"{name} must be a 1-D array with one label per vertex ({m.n_vertices}) or per face "
            f"({m.n_faces}), got {_describe(arr)}"
        )
    arr = arr.astype(np.int64)
    if arr.size and arr.min() < -1:
        raise ValueError(f"{name} must be labels >= 0, or -1 for unlabelled, got {int(arr.min())}")
    if arr.shape[0] == m.n_vertices:
        return vertex_to_face_labels(m, arr)
    return arr


def _part_names(part_names: Any, mesh: Any, top: int) -> list[str]:
    if part_names is None:
        part_names = getattr(mesh, "part_names", None)
        if part_names is None:
            return [f"part {i}" for i in range(top)]
    if isinstance(part_names, str) or not isinstance(part_names, Sequence):
        raise TypeError(f"part_names must be a sequence of str, got {_describe(part_names)}")
    names = [str(p) for p in part_names]
    if top > len(names):
        raise ValueError(f"labels go up to {top - 1} but part_names has {len(names)} names")
    return names


def _rgb(c) -> str:
    r, g, b = (int(round(255 * float(x))) for x in c[:3])
    return f"rgb({r},{g},{b})"


def _camera(vertices: np.ndarray) -> dict:
    """Look along the shape's thinnest principal axis, its longest axis up."""
    centred = vertices - vertices.mean(axis=0)
    if vertices.shape[0] < 3 or not np.isfinite(centred).all():
        return {}
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    if vt.shape[0] < 3:
        return {}
    up, thin = vt[0], vt[2]
    eye = 2.4 * thin
    return {"eye": dict(zip("xyz", map(float, eye))), "up": dict(zip("xyz", map(float, up))),
            "center": {"x": 0.0, "y": 0.0, "z": 0.0}}


def _trace(go, m: Mesh, face_labels: np.ndarray | None, n_labels: int, name: str):
    # float32 coordinates and the narrowest integer type keep the embedded arrays small
    # (plotly >= 6 writes numpy arrays as base64 typed arrays)
    v = m.vertices.astype(np.float32)
    index_type = np.uint16 if m.n_vertices <= np.iinfo(np.uint16).max else np.uint32
    f = m.faces.astype(index_type)
    common = dict(x=v[:, 0], y=v[:, 1], z=v[:, 2], i=f[:, 0], j=f[:, 1], k=f[:, 2], name=name,
                  hoverinfo="skip", showscale=False, flatshading=False,
                  lighting=dict(ambient=0.55, diffuse=0.6, specular=0.05, roughness=0.9, fresnel=0.1))
    if face_labels is None:
        return go.Mesh3d(color=_rgb(_PLAIN), **common)
    # one colour per label index, unlabelled last: a step colour scale over the face intensities
    colours = [_rgb(c) for c in label_colors(max(n_labels, 1))] + [_rgb(_MISSING)]
    k = len(colours)
    scale = []
    for idx, c in enumerate(colours):
        scale += [[idx / k, c], [(idx + 1) / k, c]]
    intensity = np.where(face_labels >= 0, face_labels, k - 1)
    intensity = intensity.astype(np.uint8 if k <= 256 else np.uint16)
    return go.Mesh3d(intensity=intensity, intensitymode="cell", colorscale=scale,
                     cmin=-0.5, cmax=k - 0.5, **common)


# Keeps the two scenes' cameras together: a turn of one (reported when the mouse is
# released, or by any relayout of its camera) is copied to the other.
_LINK_CAMERAS = """
var gd = document.getElementById('{plot_id}');
var syncing = false;
function moved(ev, scene) {
  return Object.keys(ev).some(function (key) { return key.indexOf(scene + '.camera') === 0; });
}
gd.on('plotly_relayout', function (ev) {
  if (syncing) { return; }
  var from = moved(ev, 'scene') ? 'scene' : (moved(ev, 'scene2') ? 'scene2' : null);
  if (from === null) { return; }
  var to = from === 'scene' ? 'scene2' : 'scene';
  var update = {};
  update[to + '.camera'] = JSON.parse(JSON.stringify(gd.layout[from].camera));
  syncing = true;
  Plotly.relayout(gd, update).then(function () { syncing = false; }, function () { syncing = false; });
});
"""

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>
  html, body {{ height: 100%; }}
  body {{ margin: 0; display: flex; flex-direction: column; font-family: system-ui, -apple-system, "Segoe UI", Helvetica, Arial, sans-serif;
         color: #222; background: #fff; }}
  header {{ padding: 8px 16px 0 16px; }}
  h1 {{ font-size: 18px; font-weight: 600; margin: 4px 0; }}
  .note {{ font-size: 12px; color: #666; margin: 2px 0 4px 0; }}
  #legend {{ display: flex; flex-wrap: wrap; gap: 4px 16px; list-style: none; margin: 4px 0;
             padding: 0; font-size: 13px; }}
  #legend li {{ display: flex; align-items: center; gap: 6px; }}
  .swatch {{ display: inline-block; width: 14px; height: 14px; border: 1px solid #555;
             border-radius: 2px; }}
  header {{ flex: 0 0 auto; }}
  #plot {{ flex: 1 1 auto; min-height: 360px; width: 100%; }}
</style>
</head>
<body>
<header>
<h1>{title}</h1>
<ul id="legend">
{legend}
</ul>
<p class="note">{note}</p>
</header>
<div id="plot">
{plot}
</div>
<script type="application/json" id="geodesic-tda-data">{data}</script>
</body>
</html>
"""


def plot_interactive(mesh: Any, labels: Any = None, *, truth: Any = None,
                     part_names: Sequence[str] | None = None, title: str | None = None) -> str:
    """One self-contained interactive HTML page of a mesh coloured by its part labels.

    The mesh is drawn with plotly's ``Mesh3d`` (drag to turn it, scroll to
    zoom), each part in its colour from :func:`~geodesic_tda.plotting.label_colors`
    (the palette of :func:`~geodesic_tda.plotting.plot_mesh`), under a legend of
    the part names. With ``truth``, the labels and the truth are drawn side by
    side in two scenes whose cameras turn together. plotly's script is embedded
    in the page, so it opens offline; nothing is fetched.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    labels : array_like of int, optional
        One part label per vertex (a face takes the label most of its vertices
        have, :func:`~geodesic_tda.datasets.vertex_to_face_labels`) or per face;
        ``-1`` is unlabelled (light grey). None draws the plain surface.
    truth : array_like of int, optional
        The true labels, per vertex or per face, drawn beside ``labels``.
    part_names : sequence of str, optional
        The name of each label; by default ``mesh.part_names`` when the mesh
        has them (a :class:`~geodesic_tda.datasets.LabeledMesh`), else
        ``"part 0"``, ``"part 1"``...
    title : str, optional
        The page's title and heading (default: the mesh's name, or "mesh").

    Returns
    -------
    str
        The HTML page. Most of it is plotly's script (4.8 MB for plotly 7.2);
        each view of the mesh adds about 40 bytes per vertex with plotly >= 6,
        which embeds arrays as base64 (about 100 with plotly 5).

    Raises
    ------
    ImportError
        When plotly is not installed (``pip install "geodesic-tda[html]"``).

    Examples
    --------
    >>> from geodesic_tda.plotting import plot_interactive
    >>> square = ([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> page = plot_interactive(square, [0, 1], part_names=["left", "right"])
    >>> page.startswith("<!DOCTYPE html>"), "right" in page
    (True, True)
    """
    m = as_mesh(mesh)
    if title is not None and not isinstance(title, str):
        raise TypeError(f"title must be a str, got {_describe(title)}")
    if truth is not None and labels is None:
        raise ValueError("truth is drawn beside labels: give labels too")
    fl = None if labels is None else _face_labels(labels, m, "labels")
    ft = None if truth is None else _face_labels(truth, m, "truth")
    given = [x for x in (fl, ft) if x is not None]
    top = max((int(x.max()) + 1 for x in given if x.size), default=0)
    names = _part_names(part_names, mesh, top) if given else []
    n_labels = max(len(names), top)
    go, make_subplots = _plotly()

    if title is None:
        title = getattr(mesh, "name", None) or getattr(m, "name", None) or "mesh"
        if not isinstance(title, str):
            title = str(title)
    camera = _camera(m.vertices)
    scene = dict(xaxis=dict(visible=False), yaxis=dict(visible=False), zaxis=dict(visible=False),
                 aspectmode="data", camera=camera, dragmode="turntable")
    if ft is None:
        fig = go.Figure(_trace(go, m, fl, n_labels, "labels"))
        fig.update_layout(scene=scene)
    else:
        fig = make_subplots(rows=1, cols=2, specs=[[{"type": "scene"}, {"type": "scene"}]],
                            subplot_titles=("prediction", "truth"), horizontal_spacing=0.01)
        fig.add_trace(_trace(go, m, fl, n_labels, "prediction"), row=1, col=1)
        fig.add_trace(_trace(go, m, ft, n_labels, "truth"), row=1, col=2)
        fig.update_layout(scene=scene, scene2=scene)
    fig.update_layout(margin=dict(l=0, r=0, t=30 if ft is not None else 0, b=0), showlegend=False,
                      paper_bgcolor="white", autosize=True)
    plot = fig.to_html(full_html=False, include_plotlyjs=True, div_id=_DIV_ID,
                       default_width="100%", default_height="100%",
                       config={"displaylogo": False, "responsive": True},
                       post_script=_LINK_CAMERAS if ft is not None else None)

    palette = label_colors(max(n_labels, 1))
    items = [(names[i] if i < len(names) else f"part {i}", _rgb(palette[i])) for i in range(n_labels)]
    if any((x < 0).any() for x in given):
        items.append(("unlabelled", _rgb(_MISSING)))
    legend = "\n".join(
        f'<li><span class="swatch" style="background:{c}"></span>{html.escape(n)}</li>' for n, c in items
    )
    note = (f"{m.n_vertices} vertices, {m.n_faces} faces. Drag to turn, scroll to zoom"
            + (", double-click to reset; the two views turn together." if ft is not None
               else ", double-click to reset."))
    data = {
        "n_vertices": m.n_vertices,
        "n_faces": m.n_faces,
        "part_names": [n for n, _ in items],
        "colours": [c for _, c in items],
        "views": ["prediction", "truth"] if ft is not None else (["labels"] if fl is not None else []),
    }
    return _PAGE.format(
        title=html.escape(title), legend=legend, note=html.escape(note), plot=plot,
        data=json.dumps(data).replace("</", "<\\/"),
    )


def save_html(path: str | os.PathLike, mesh: Any, labels: Any = None, *, truth: Any = None,
              part_names: Sequence[str] | None = None, title: str | None = None) -> Path:
    """Write :func:`plot_interactive`'s page to ``path`` (UTF-8), atomically; returns the path.

    Parameters are those of :func:`plot_interactive`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from geodesic_tda.plotting import save_html
    >>> square = ([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> p = save_html(pathlib.Path(tempfile.mkdtemp()) / "square.html", square, [0, 1])
    >>> p.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    True
    """
    if not isinstance(path, (str, os.PathLike)) or isinstance(path, bool):
        raise TypeError(f"path must be a file path (str or os.PathLike), got {_describe(path)}")
    page = plot_interactive(mesh, labels, truth=truth, part_names=part_names, title=title)
    data = page.encode("utf-8")
    return atomic_write(path, lambda fh: fh.write(data), suffix=".html")

