"""Pictures: shaded meshes coloured by values or labels, persistence diagrams, and the
atomic PNG writer (:func:`save_figure`); matplotlib with the Agg backend. And one
interactive HTML page of a labelled mesh (plotly, optional: ``geodesic-tda[html]``).

The modules: :mod:`.figures` (meshes, diagrams, saving), :mod:`.interactive`
(:func:`plot_interactive`, :func:`save_html`).
"""

from .figures import label_colors, plot_diagram, plot_diagrams, plot_mesh, save_figure
from .interactive import plot_interactive, save_html

__all__ = ["plot_mesh", "plot_diagram", "plot_diagrams", "save_figure", "label_colors",
           "plot_interactive", "save_html"]
