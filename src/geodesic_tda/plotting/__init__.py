"""Pictures: shaded meshes coloured by values or labels, persistence diagrams, the stability
experiments, and the atomic figure writer (:func:`save_figure`); matplotlib's object API
(no ``pyplot``), so it runs headless. And one interactive HTML page of a labelled mesh
(plotly, optional: ``pip install "geodesic-tda[html]"``).

The modules: :mod:`.mesh` (meshes, the label palette), :mod:`.diagrams` (persistence
diagrams), :mod:`.stability` (the stability experiments' figures), :mod:`.figure` (saving),
:mod:`.interactive` (:func:`plot_interactive`, :func:`save_html`).
"""

from .diagrams import plot_diagram, plot_diagrams
from .figure import image_format, save_figure
from .interactive import plot_interactive, save_html
from .mesh import label_colors, plot_both_sides, plot_mesh, plot_truth_and_prediction
from .stability import plot_bound_scatter, plot_diagram_overlay, stability_figure

__all__ = [
    "plot_mesh",
    "plot_both_sides",
    "plot_truth_and_prediction",
    "label_colors",
    "plot_diagram",
    "plot_diagrams",
    "plot_diagram_overlay",
    "plot_bound_scatter",
    "stability_figure",
    "save_figure",
    "image_format",
    "plot_interactive",
    "save_html",
]
