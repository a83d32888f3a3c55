"""Mesh pictures: they are written, are valid PNGs, show something, and the colours mean what
they say."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PSB_ROOT
from matplotlib.colors import rgb_to_hsv, to_rgb
from matplotlib.figure import Figure
from png_checks import check_png, non_background

import geodesic_tda as gt
from geodesic_tda.datasets import HUMAN_PARTS, make_humanoid
from geodesic_tda.plotting import label_colors, plot_mesh, save_figure
from geodesic_tda.plotting import mesh as plotting_figures


def _two_triangles():
    """Two separate triangles in the plane z = 0 (so the auto view looks along z)."""
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [3, 0, 0], [4, 0, 0], [3, 1, 0]], dtype=float)
    f = np.array([[0, 1, 2], [3, 4, 5]])
    return gt.Mesh(v, f)


def test_humanoid_labels_png(humanoid, tmp_path):
    ax = plot_mesh(humanoid, labels=humanoid.vertex_labels, title="parts")
    path = save_figure(ax.figure, tmp_path / "labels.png")
    img = check_png(path, min_bytes=20000)
    drawn = non_background(img)
    assert 0.05 < drawn.mean() < 0.9
    # the legend names every part present, with the LabeledMesh's own part names
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert texts == list(HUMAN_PARTS)
    # the colours of several distinct parts are in the picture (hue of tab10 colours survives shading)
    hsv = rgb_to_hsv(img[drawn & (rgb_to_hsv(img)[..., 1] > 0.35)])
    for name in ("tab:blue", "tab:orange", "tab:green", "tab:red"):
        h = rgb_to_hsv(np.array(to_rgb(name)))[0]
        dist = np.minimum(np.abs(hsv[:, 0] - h), 1 - np.abs(hsv[:, 0] - h))
        assert np.mean(dist < 0.02) > 0.005, name


def test_values_png_with_basepoint_and_colorbar(humanoid, tmp_path):
    d = gt.MeshGraph(humanoid).distances([5])[0]
    ax = plot_mesh(humanoid, values=d, basepoint=5, colorbar_label="distance")
    fig = ax.figure
    (cbar,) = ax.child_axes  # the colour bar, inset in the mesh's axes
    assert cbar.get_ylabel() == "distance"
    lo, hi = cbar.get_ylim()
    assert np.isclose(lo, d.min()) and np.isclose(hi, d.max())
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["basepoint 5"]
    img = check_png(save_figure(fig, tmp_path / "dist.png"))
    assert non_background(img).mean() > 0.05
    # the basepoint marker is pure red, which viridis never is
    red = (img[..., 0] > 0.85) & (img[..., 1] < 0.15) & (img[..., 2] < 0.15)
    assert red.sum() > 10


def _face_rgb(mesh, ax=None, **kwargs):
    """The shaded colours of each face, in face order, checked against what was drawn."""
    m = gt.as_mesh(mesh)
    view = plotting_figures._as_view(kwargs.pop("view", None))
    names = kwargs.pop("part_names", getattr(mesh, "part_names", None))
    rgb = plotting_figures._prepare(m, kwargs.get("values"), kwargs.get("labels"), names, "viridis", view)[2]
    if ax is not None:  # matplotlib draws the same colours, sorted by depth
        drawn = ax.collections[0].get_facecolor()[:, :3]
        key = lambda a: a[np.lexsort(a.T[::-1])]  # noqa: E731
        assert np.allclose(key(drawn), key(rgb))
    return rgb


def test_plain_mesh_is_shaded(sphere):
    ax = plot_mesh(sphere)
    rgb = _face_rgb(sphere, ax)
    brightness = rgb.sum(axis=1)
    # Lambert: one base colour scaled by ambient + diffuse * |n . l|, in [ambient, 1]
    ratio = brightness / brightness.max()
    assert ratio.min() >= plotting_figures._AMBIENT - 1e-9
    assert ratio.max() - ratio.min() > 0.3
    base = rgb / rgb.sum(axis=1, keepdims=True)
    assert np.allclose(base, base[0], atol=1e-3)  # same hue everywhere, only the shade changes


def test_shading_follows_normals():
    """A face facing the light is brighter than one seen edge-on."""
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    f = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    ax = plot_mesh((v, f), view=(0.0, 0.0))  # camera on +x, light near it
    b = _face_rgb((v, f), ax, view=(0.0, 0.0)).sum(axis=1)
    # face [0, 2, 3] lies in the plane x = 0, facing the camera; [0, 1, 2] is horizontal
    assert b[2] > b[0]


def test_per_face_values_and_labels(sphere):
    m = gt.as_mesh(sphere)
    ax = plot_mesh(m, values=np.arange(m.n_faces, dtype=float))
    assert len(ax.collections[0].get_facecolor()) == m.n_faces
    labels = (m.vertices[m.faces].mean(axis=1)[:, 2] > 0).astype(int)
    ax = plot_mesh(m, labels=labels, part_names=["south", "north"])
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["south", "north"]


def test_vertex_labels_to_faces_majority():
    v = np.zeros((5, 3))
    v[:, 0] = np.arange(5)
    v[:, 1] = [0, 1, 0, 1, 2]
    m = gt.Mesh(v, [[0, 1, 2], [1, 2, 3], [2, 3, 4]])
    fl = plotting_figures._face_labels([0, 1, 1, 2, 0], m)
    # faces (0,1,1) -> 1, (1,1,2) -> 1, (1,2,0) all differ -> first vertex's label
    assert fl.tolist() == [1, 1, 1]
    fl = plotting_figures._face_labels([0, 0, 1, 1, 2], m)
    assert fl.tolist() == [0, 1, 1]


def test_label_colours_in_faces():
    m = _two_triangles()
    ax = plot_mesh(m, labels=np.array([0, 1]))
    rgb = _face_rgb(m, ax, labels=np.array([0, 1]))
    for face, name in ((0, "tab:blue"), (1, "tab:orange")):
        expected = np.array(to_rgb(name))
        scale = rgb[face] / expected
        assert np.allclose(scale, scale[0], atol=1e-6)  # the label colour times one shade
    # unlabelled faces are grey, and listed as such
    ax = plot_mesh(m, labels=np.array([-1, 0]))
    grey = _face_rgb(m, ax, labels=np.array([-1, 0]))[0]
    assert np.allclose(grey, grey[0])
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["part 0", "unlabelled"]


def test_unreachable_values_are_grey():
    m = _two_triangles()
    with pytest.warns(gt.SeveralComponentsWarning):
        d = gt.MeshGraph(m).distances([0])[0]
    assert np.isinf(d[3:]).all()
    ax = plot_mesh(m, values=d)
    rgb = _face_rgb(m, ax, values=d)
    assert np.allclose(rgb[1], rgb[1, 0])  # grey
    assert not np.allclose(rgb[0], rgb[0, 0])  # a viridis colour


def test_label_colors_distinct():
    for n in (1, 8, 10, 20, 40):
        c = label_colors(n)
        assert c.shape == (n, 3)
        assert np.all((0 <= c) & (c <= 1))
        if n > 1:
            d = np.linalg.norm(c[:, None] - c[None], axis=-1)
            assert d[~np.eye(n, dtype=bool)].min() > 0.05
    with pytest.raises(ValueError, match="n_labels must be an int >= 0"):
        label_colors(-1)


def test_auto_frame_standing_and_lying():
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(500, 3)) * [0.5, 0.1, 2.0]  # tall (z), thin in y: a standing figure
    frame = plotting_figures._auto_frame(pts)
    assert np.allclose(frame @ frame.T, np.eye(3), atol=1e-9)
    assert np.isclose(np.linalg.det(frame), 1.0)
    right, depth, up = frame
    assert np.allclose(up, [0, 0, 1], atol=1e-3)  # z up (orthogonal to the viewing direction)
    assert abs(depth[1]) > 0.99  # looking along the thin axis
    pts = rng.normal(size=(500, 3)) * [2.0, 1.0, 0.1]  # lying flat: seen from above
    right, depth, up = plotting_figures._auto_frame(pts)
    assert abs(depth[2]) > 0.99 and abs(right[0]) > 0.99
    assert np.isclose(np.linalg.det(np.stack([right, depth, up])), 1.0)


def test_plot_mesh_into_given_axes(humanoid):
    fig = Figure()
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    assert plot_mesh(humanoid, ax=ax, view=(20, 30)) is ax
    assert (ax.elev, ax.azim) == (20, 30)


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        (dict(values=np.zeros(3)), ValueError, r"values must be a 1-D array with one value per vertex \(\d+\) or per face"),
        (dict(labels=np.zeros(7, dtype=int)), ValueError, "labels must be a 1-D array with one label per vertex"),
        (dict(labels=np.full(1500, 0.5)), TypeError, "labels must be integer label indices"),
        (dict(labels=np.full(1500, -2)), ValueError, "labels must be >= -1"),
        (dict(values=np.array(["a"] * 10)), TypeError, "values must be real numbers"),
        (dict(basepoint=10**6), IndexError, r"basepoint must be in 0\.\.\d+"),
        (dict(basepoint=1.5), TypeError, "basepoint must be a vertex index"),
        (dict(view=(1, 2, 3)), ValueError, r"view must be None or 'front' \(automatic\), 'back'"),
        (dict(view="side"), ValueError, "view must be None or 'front'"),
        (dict(cmap="no-such-map"), ValueError, "cmap must be the name of a matplotlib colour map"),
        (dict(part_names="head"), TypeError, "part_names must be a sequence of str"),
    ],
)
def test_plot_mesh_errors(kwargs, exc, match):
    m = make_humanoid(n_vertices=1500, seed=3, return_labels=False)
    if "labels" in kwargs and kwargs["labels"].shape == (1500,):
        kwargs["labels"] = np.resize(kwargs["labels"], m.n_vertices)
    with pytest.raises(exc, match=match):
        plot_mesh(m, **kwargs)


def test_plot_mesh_more_errors(sphere):
    m = gt.as_mesh(sphere)
    with pytest.raises(ValueError, match="give values or labels, not both"):
        plot_mesh(m, values=np.zeros(m.n_vertices), labels=np.zeros(m.n_vertices, dtype=int))
    with pytest.raises(ValueError, match="labels go up to 3 but part_names has 2 names"):
        plot_mesh(m, labels=np.full(m.n_vertices, 3), part_names=["a", "b"])
    with pytest.raises(TypeError, match="ax must be a 3-D matplotlib Axes"):
        plot_mesh(m, ax=Figure().add_subplot())
    with pytest.raises(TypeError, match="must be a geodesic_tda.Mesh"):
        plot_mesh(42)


@pytest.mark.skipif(not (PSB_ROOT / "Human").is_dir(),
                    reason=f"Labeled PSB data not found at {PSB_ROOT}")
def test_real_mesh_picture(tmp_path):

    from geodesic_tda.datasets import load_labeled_psb

    if not (PSB_ROOT / "Human").is_dir():
        pytest.skip(f"Labeled PSB data not present at {PSB_ROOT}")
    [m] = load_labeled_psb(PSB_ROOT, "Human", ids=[1])
    ax = plot_mesh(m, labels=m.face_labels, title="Human 1")
    img = check_png(save_figure(ax, tmp_path / "human1.png"), min_bytes=20000)
    assert non_background(img).mean() > 0.03
    names = [t.get_text() for t in ax.get_legend().get_texts()]
    assert names == [m.part_names[i] for i in np.unique(m.face_labels)]


def test_truth_and_prediction_legends(sphere):
    # the left panel names the true parts; the right one has a legend only where it shows a
    # part the truth lacks, and then names the parts it shows
    from geodesic_tda.plotting import plot_truth_and_prediction

    up = (np.asarray(sphere.vertices)[:, 2] > 0).astype(int)
    names = ["south", "north", "equator"]

    def legends(fig):
        return [[t.get_text() for t in ax.get_legend().get_texts()] if ax.get_legend() else None
                for ax in fig.axes]

    assert legends(plot_truth_and_prediction(sphere, up, 1 - up, names)) == [["south", "north"], None]
    band = np.where(np.abs(np.asarray(sphere.vertices)[:, 2]) < 0.3, 2, up)
    assert legends(plot_truth_and_prediction(sphere, up, band, names)) == [["south", "north"],
                                                                          ["south", "north", "equator"]]


def test_back_view_is_the_front_view_half_a_turn_about_up(humanoid):
    # "front" is the automatic view; "back" has the same camera angles on the display
    # coordinates turned half a turn about the up axis (right and depth negated)
    m = gt.as_mesh(humanoid)

    def prepared(view):
        return plotting_figures._prepare(m, None, None, None, "viridis", plotting_figures._as_view(view))

    front, same, back = prepared(None), prepared("front"), prepared("back")
    assert np.array_equal(front[0], same[0])
    assert np.allclose(back[0], front[0] * np.array([-1.0, -1.0, 1.0]))
    assert back[3:5] == front[3:5]
    # the camera sees the other side: the nearest drawn point of each view lies on opposite sides
    cam = plotting_figures._camera(*front[3:5])
    assert np.argmax(front[0] @ cam) != np.argmax(back[0] @ cam)


def test_truth_and_prediction_from_both_sides(sphere, tmp_path):
    from geodesic_tda.plotting import plot_truth_and_prediction

    up = (np.asarray(sphere.vertices)[:, 2] > 0).astype(int)
    fig = plot_truth_and_prediction(sphere, up, 1 - up, ["south", "north"], title="flipped", both_sides=True)
    assert [ax.get_title() for ax in fig.axes] == ["true parts", "flipped", "true parts (from the other side)",
                                                   "predicted parts (from the other side)"]
    assert [ax.get_legend() is not None for ax in fig.axes] == [True, False, False, False]
    img = check_png(save_figure(fig, tmp_path / "both.png"))
    half = img.shape[0] // 2
    assert non_background(img[:half]).mean() > 0.03 and non_background(img[half:]).mean() > 0.03
    with pytest.raises(TypeError, match="both_sides must be True or False"):
        plot_truth_and_prediction(sphere, up, up, both_sides="yes")


def test_both_sides_of_one_labelling(sphere, tmp_path):
    from geodesic_tda.plotting import plot_both_sides

    up = (np.asarray(sphere.vertices)[:, 2] > 0).astype(int)
    fig = plot_both_sides(sphere, up, ["south", "north"], title="halves")
    assert [ax.get_title() for ax in fig.axes] == ["halves", "from the other side"]
    assert [ax.get_legend() is not None for ax in fig.axes] == [True, False]
    img = check_png(save_figure(fig, tmp_path / "sides.png"))
    half = img.shape[1] // 2
    assert non_background(img[:, :half]).mean() > 0.03 and non_background(img[:, half:]).mean() > 0.03
