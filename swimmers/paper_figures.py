"""Figs. 2, 3 and 4 of "Purcell swimmer near a wall": the former path of :mod:`swimmers.paper.figures`.

Everything is defined in :mod:`swimmers.paper.figures`; this module re-exports its names so that
``import swimmers.paper_figures`` and ``python -m swimmers.paper_figures [--out DIR] [--quick | --full]``
keep working.
"""

from __future__ import annotations

from .paper.figures import ATOL as ATOL
from .paper.figures import FIT_RANGE as FIT_RANGE
from .paper.figures import GRIDS as GRIDS
from .paper.figures import LAM as LAM
from .paper.figures import LAMBDA_STAR as LAMBDA_STAR
from .paper.figures import NEAR_TILTS as NEAR_TILTS
from .paper.figures import RTOL as RTOL
from .paper.figures import THIRD as THIRD
from .paper.figures import WORD as WORD
from .paper.figures import Y0 as Y0
from .paper.figures import L as L
from .paper.figures import R as R
from .paper.figures import compute as compute
from .paper.figures import fig2 as fig2
from .paper.figures import fig3 as fig3
from .paper.figures import fig4 as fig4
from .paper.figures import fitted_order as fitted_order
from .paper.figures import grid_sizes as grid_sizes
from .paper.figures import h3_closed_form as h3_closed_form
from .paper.figures import key_numbers as key_numbers
from .paper.figures import main as main
from .paper.figures import normalised_displacement as normalised_displacement
from .paper.figures import paper_params as paper_params
from .paper.figures import start as start
from .paper.figures import summary as summary
from .paper.figures import system as system
from .paper.figures import tilt_sweep as tilt_sweep
from .paper.figures import vertex as vertex
from .paper.figures import write_fig2 as write_fig2
from .paper.figures import write_fig3 as write_fig3
from .paper.figures import write_fig4 as write_fig4
from .paper.figures import write_figures as write_figures
from .paper.figures import zero_crossing as zero_crossing
from .paper.figures import __all__ as __all__  # noqa: F401  (the same public names)

if __name__ == "__main__":
    main()
