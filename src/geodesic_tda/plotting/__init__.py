"""Pictures: shaded meshes coloured by values or labels, persistence diagrams, and the
atomic PNG writer (:func:`save_figure`); matplotlib with the Agg backend.

The modules: :mod:`.figures` (meshes, diagrams, saving).
"""

from .figures import label_colors, plot_diagram, plot_diagrams, plot_mesh, save_figure

__all__ = ["plot_mesh", "plot_diagram", "plot_diagrams", "save_figure", "label_colors"]
