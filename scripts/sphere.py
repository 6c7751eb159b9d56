"""What scripts/fig6.py and fig10.py share: their command line (a sweep file, a PNG) and the unit
sphere the normalised end-to-end vector lives on."""
import argparse

import numpy as np


def arguments(doc):
    """The sweep file and the PNG to draw, from the command line."""
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep")
    ap.add_argument("png")
    return ap.parse_args()


def unit_sphere(fig, position, title):
    """A 3-D axes at `position` of `fig` with the unit sphere faint in it, X the flow, Y the
    gradient, Z the vorticity."""
    ax = fig.add_subplot(*position, projection="3d")
    u, v = np.mgrid[0 : 2 * np.pi : 30j, 0 : np.pi : 15j]
    ax.plot_wireframe(np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v), color="0.86", lw=0.4)
    ax.set_xlabel("X (flow)")
    ax.set_ylabel("Y (gradient)")
    ax.set_zlabel("Z (vorticity)")
    ax.set_title(title, fontsize=10)
    return ax
