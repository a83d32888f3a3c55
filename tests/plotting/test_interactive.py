"""The interactive HTML page: what it holds (read back from the page's own text), that it
needs nothing from the network, its errors, and that it renders in headless Chromium
(skipped, with the reason, when playwright or a Chromium is missing)."""

from __future__ import annotations

import base64
import html.parser
import json
import os
import shutil
import sys

import numpy as np
import pytest

import geodesic_tda as gt
from geodesic_tda.datasets import make_humanoid, vertex_to_face_labels
from geodesic_tda.plotting import label_colors, plot_interactive, save_html

pytest.importorskip("plotly", reason='plotly is not installed (pip install "geodesic-tda[html]")')


@pytest.fixture(scope="module")
def human():
    return make_humanoid(1500, seed=3)


@pytest.fixture(scope="module")
def prediction(human):
    rng = np.random.default_rng(0)
    pred = human.vertex_labels.copy()
    flip = rng.random(pred.size) < 0.1
    pred[flip] = rng.integers(0, human.n_parts, flip.sum())
    return pred


# -- reading the page back -----------------------------------------------------------------
class _Tags(html.parser.HTMLParser):
    """Every start tag with its attributes, the open/close balance, and the text of
    the data block."""

    VOID = {"meta", "link", "br", "img", "input", "hr", "source", "area", "base", "col", "wbr"}

    def __init__(self):
        super().__init__()
        self.tags, self.stack, self.unbalanced = [], [], []
        self.data_block, self._in_data = "", False

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.append((tag, attrs))
        if tag not in self.VOID:
            self.stack.append(tag)
        self._in_data = tag == "script" and attrs.get("id") == "geodesic-tda-data"

    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1] != tag:
            self.unbalanced.append(tag)
        else:
            self.stack.pop()
        self._in_data = False

    def handle_data(self, data):
        if self._in_data:
            self.data_block += data


def parse(page: str) -> _Tags:
    p = _Tags()
    p.feed(page)
    p.close()
    return p


def figure(page: str) -> tuple[list, dict]:
    """The traces and layout of the page's ``Plotly.newPlot(id, data, layout, config)`` call."""
    dec = json.JSONDecoder()
    i = page.rindex("Plotly.newPlot(") + len("Plotly.newPlot(")  # after the embedded plotly.js
    values = []
    for _ in range(3):
        while page[i] in " \n\t\r,":
            i += 1
        value, i = dec.raw_decode(page, i)
        values.append(value)
    return values[1], values[2]


def array(value) -> np.ndarray:
    """A trace array as plotly wrote it: a list, or a base64 typed array (plotly >= 6)."""
    if isinstance(value, dict):
        return np.frombuffer(base64.b64decode(value["bdata"]), dtype=np.dtype(value["dtype"]))
    return np.asarray(value)


def colour_at(trace: dict, value: float) -> str:
    """The colour the trace's step colour scale gives an intensity."""
    t = (value - trace["cmin"]) / (trace["cmax"] - trace["cmin"])
    stops = trace["colorscale"]
    for (a, ca), (b, cb) in zip(stops, stops[1:]):
        if a <= t <= b:
            assert ca == cb, "the colour scale must be a step at each label"
            return ca
    raise AssertionError(f"intensity {value} is outside the colour scale")


def rgb(c) -> str:
    return "rgb({},{},{})".format(*(int(round(255 * x)) for x in c[:3]))


# -- the page's content ---------------------------------------------------------------------
def test_page_parses_and_holds_the_mesh_labels_and_legend(human, prediction):
    page = plot_interactive(human, prediction, truth=human.face_labels, title="a <humanoid>")
    tags = parse(page)
    assert not tags.unbalanced and not tags.stack
    assert [t for t, _ in tags.tags][:1] == ["html"]
    assert "<title>a &lt;humanoid&gt;</title>" in page  # escaped
    data = json.loads(tags.data_block)
    assert data["n_vertices"] == human.n_vertices and data["n_faces"] == human.n_faces
    assert data["part_names"] == list(human.part_names)
    assert data["colours"] == [rgb(c) for c in label_colors(human.n_parts)]
    assert data["views"] == ["prediction", "truth"]
    # the legend: one entry per part, its swatch in the part's colour
    for name, colour in zip(human.part_names, data["colours"]):
        assert f'<span class="swatch" style="background:{colour}"></span>{name}</li>' in page

    traces, layout = figure(page)
    assert [t["type"] for t in traces] == ["mesh3d", "mesh3d"]
    assert {traces[0]["scene"], traces[1]["scene"]} == {"scene", "scene2"}
    want = {"prediction": vertex_to_face_labels(human, prediction), "truth": human.face_labels}
    for t in traces:
        xyz = np.stack([array(t[c]) for c in "xyz"], axis=1)
        assert xyz.shape == (human.n_vertices, 3)
        assert np.allclose(xyz, human.vertices, rtol=1e-6, atol=1e-6)  # float32 on the page
        faces = np.stack([array(t[c]) for c in "ijk"], axis=1).astype(np.int64)
        assert np.array_equal(faces, human.faces)
        assert t["intensitymode"] == "cell"
        shown = array(t["intensity"]).astype(np.int64)
        assert np.array_equal(shown, want[t["name"]])
        palette = label_colors(human.n_parts)
        for lab in np.unique(shown):
            assert colour_at(t, lab) == rgb(palette[lab])
    assert layout["scene"]["aspectmode"] == "data"


def test_page_needs_nothing_from_the_network(human, prediction):
    import plotly.offline

    page = plot_interactive(human, prediction, truth=human.face_labels)
    tags = parse(page)
    for tag, attrs in tags.tags:
        assert not (tag == "script" and "src" in attrs), f"external script: {attrs}"
        assert not (tag == "link" and "href" in attrs), f"external link: {attrs}"
        assert not (tag in ("img", "iframe") and "src" in attrs)
    assert "@import" not in page
    assert plotly.offline.get_plotlyjs() in page  # plotly.js itself, embedded


def test_unlabelled_faces_plain_surface_and_part_names(human):
    labels = human.face_labels.copy()
    labels[:10] = -1
    page = plot_interactive(human, labels, part_names=[f"p{i}" for i in range(human.n_parts)])
    data = json.loads(parse(page).data_block)
    assert data["part_names"] == [f"p{i}" for i in range(human.n_parts)] + ["unlabelled"]
    (trace,), _ = figure(page)
    shown = array(trace["intensity"])
    assert colour_at(trace, shown[0]) == data["colours"][-1] == "rgb(199,199,199)"
    # a plain mesh: one colour, no legend; names default to "part i"
    plain = plot_interactive(gt.Mesh(human.vertices, human.faces))
    assert json.loads(parse(plain).data_block)["part_names"] == []
    (trace,), _ = figure(plain)
    assert "intensity" not in trace and "color" in trace
    page = plot_interactive(gt.Mesh(human.vertices, human.faces), human.face_labels)
    assert json.loads(parse(page).data_block)["part_names"] == [f"part {i}" for i in range(human.n_parts)]


def test_save_html_writes_the_page_atomically(tmp_path, human, prediction):
    p = save_html(tmp_path / "view.html", human, prediction, truth=human.face_labels, title="t")
    assert p == tmp_path / "view.html"
    assert p.read_text(encoding="utf-8") == plot_interactive(human, prediction, truth=human.face_labels,
                                                             title="t")
    assert sorted(os.listdir(tmp_path)) == ["view.html"]  # no temporary file left
    with pytest.raises(FileNotFoundError, match="does not exist"):
        save_html(tmp_path / "missing" / "view.html", human, prediction)
    with pytest.raises(TypeError, match="path must be a file path"):
        save_html(3, human, prediction)


def test_page_size_of_a_large_mesh():
    import plotly.offline
    import trimesh

    big = trimesh.creation.icosphere(subdivisions=6)  # 40962 vertices, 81920 faces
    labels = (big.vertices[:, 2] > 0).astype(int) + (big.vertices[:, 0] > 0.5)
    page = plot_interactive(big, labels, truth=labels)
    mesh_bytes = len(page.encode()) - len(plotly.offline.get_plotlyjs())
    # two views: coordinates as float32, faces as uint16/uint32, labels as uint8 (plotly >= 6
    # writes them base64, about 35 bytes per vertex a view); plotly 5 writes text lists
    per_vertex = mesh_bytes / (2 * len(big.vertices))
    assert per_vertex < (60 if int(__import__("plotly").__version__.split(".")[0]) >= 6 else 200)


# -- errors ------------------------------------------------------------------------------------
def test_bad_input(human, prediction):
    with pytest.raises(TypeError, match="labels must be integer part labels"):
        plot_interactive(human, prediction.astype(float))
    with pytest.raises(ValueError, match=rf"one label per vertex \({human.n_vertices}\) or per face"):
        plot_interactive(human, prediction[:-1])
    with pytest.raises(ValueError, match="truth must be a 1-D array"):
        plot_interactive(human, prediction, truth=human.face_labels[:5])
    with pytest.raises(ValueError, match="labels must be labels >= 0, or -1"):
        plot_interactive(human, prediction - 2)
    with pytest.raises(ValueError, match="truth is drawn beside labels"):
        plot_interactive(human, truth=human.face_labels)
    with pytest.raises(ValueError, match="part_names has 2 names"):
        plot_interactive(human, prediction, part_names=["a", "b"])
    with pytest.raises(TypeError, match="part_names must be a sequence of str"):
        plot_interactive(human, prediction, part_names="head")
    with pytest.raises(TypeError, match="title must be a str"):
        plot_interactive(human, prediction, title=3)
    with pytest.raises(TypeError, match="labels must be an array of integer labels"):
        plot_interactive(human, "head")


def test_missing_plotly_says_how_to_install(monkeypatch, human):
    monkeypatch.setitem(sys.modules, "plotly", None)  # import plotly now raises ImportError
    with pytest.raises(ImportError, match=r'pip install "geodesic-tda\[html\]"'):
        plot_interactive(human, human.face_labels)


# -- in a browser ------------------------------------------------------------------------------
def _chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("no Chromium found (apt-get install -y chromium): the page is not opened in a browser")


def test_page_renders_in_headless_chromium(tmp_path, human, prediction):
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (pip install playwright)")
    executable = _chromium()
    path = save_html(tmp_path / "view.html", human, prediction, truth=human.face_labels, title="humanoid")
    errors, outside = [], []
    with sync_api.sync_playwright() as pw:
        try:
            browser = pw.chromium.launch(executable_path=executable, headless=True)
        except Exception as exc:  # a Chromium that cannot start here says why
            pytest.skip(f"Chromium at {executable} did not start: {exc}")
        try:
            page = browser.new_page(viewport={"width": 1200, "height": 700})
            page.on("pageerror", lambda exc: errors.append(f"pageerror: {exc}"))
            page.on("console", lambda msg: errors.append(f"console: {msg.text}") if msg.type == "error" else None)

            def offline(route):
                if route.request.url.startswith("file://"):
                    route.continue_()
                else:
                    outside.append(route.request.url)
                    route.abort()

            page.route("**/*", offline)
            page.goto(path.as_uri())
            page.wait_for_selector(".js-plotly-plot .gl-container canvas", state="attached", timeout=120_000)
            page.wait_for_function(
                "() => { const gd = document.querySelector('.js-plotly-plot');"
                " return gd && gd._fullLayout && gd._fullData && gd._fullData.length === 2; }",
                timeout=120_000,
            )
            page.wait_for_timeout(500)
            got = page.evaluate(
                "() => { const gd = document.querySelector('.js-plotly-plot');"
                " return {n: gd._fullData.map(t => t.x.length), faces: gd._fullData.map(t => t.i.length),"
                " truth: Array.from(gd._fullData[1].intensity),"
                " legend: Array.from(document.querySelectorAll('#legend li')).map(li => li.textContent),"
                " text: document.body.innerText}; }"
            )
            shot = tmp_path / "view.png"
            page.screenshot(path=str(shot))

            # turning the left view turns the right one with it
            box = page.locator(".js-plotly-plot").bounding_box()
            x, y = box["x"] + box["width"] * 0.25, box["y"] + box["height"] * 0.55
            before = page.evaluate("() => document.querySelector('.js-plotly-plot').layout.scene2.camera.eye")
            page.mouse.move(x, y)
            page.mouse.down()
            page.mouse.move(x + 150, y + 20, steps=6)
            page.mouse.up()
            try:
                page.wait_for_function(
                    "() => { const l = document.querySelector('.js-plotly-plot').layout;"
                    " const a = l.scene.camera.eye, b = l.scene2.camera.eye;"
                    " return Math.abs(a.x - b.x) + Math.abs(a.y - b.y) + Math.abs(a.z - b.z) < 1e-9; }",
                    timeout=60_000,
                )
            except sync_api.TimeoutError:
                pytest.fail(f"the right view did not follow the left one; page errors: {errors}")
            after = page.evaluate("() => document.querySelector('.js-plotly-plot').layout.scene2.camera.eye")
        finally:
            browser.close()
    assert not errors, errors
    assert not outside, f"the page asked the network for {outside}"
    assert got["n"] == [human.n_vertices] * 2 and got["faces"] == [human.n_faces] * 2
    assert got["truth"] == human.face_labels.tolist()
    assert got["legend"] == list(human.part_names)
    assert "WebGL" not in got["text"]  # plotly's "WebGL is not supported" notice
    assert max(abs(after[c] - before[c]) for c in "xyz") > 1e-3  # the drag did turn the camera
    # the screenshot shows the two meshes: coloured pixels in each half below the header
    from matplotlib.image import imread

    img = imread(shot)[..., :3]
    body = img[int(img.shape[0] * 0.25):]
    coloured = (body.max(axis=2) - body.min(axis=2)) > 0.15
    half = body.shape[1] // 2
    assert coloured[:, :half].mean() > 0.02 and coloured[:, half:].mean() > 0.02
