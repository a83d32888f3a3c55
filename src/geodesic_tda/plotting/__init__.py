"""Pictures: shaded meshes coloured by values or labels, persistence diagrams, the stability
experiments, and the atomic figure writer (:func:`save_figure`); matplotlib's object API
(no ``pyplot``), so it runs headless.

The modules: :mod:`.mesh` (meshes, the label palette), :mod:`.diagrams` (persistence
diagrams), :mod:`.stability` (the stability experiments' figures), :mod:`.figure` (saving).
"""

from .diagrams import plot_diagram, plot_diagrams
from .figure import image_format, save_figure
from .mesh import label_colors, plot_mesh, plot_truth_and_prediction
from .stability import plot_bound_scatter, plot_diagram_overlay, stability_figure

__all__ = [
    "plot_mesh",
    "plot_truth_and_prediction",
    "label_colors",
    "plot_diagram",
    "plot_diagrams",
    "plot_diagram_overlay",
    "plot_bound_scatter",
    "stability_figure",
    "save_figure",
    "image_format",
]
