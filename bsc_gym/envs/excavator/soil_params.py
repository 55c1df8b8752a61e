"""Layout of the float parameter vector ``g`` the compiled soil kernels take.

:attr:`~.soil.SoilGrid.params` fills it from the grid and soil configs;
:mod:`.soil_kernels` reads it. Kept apart from the kernels so that building a grid
imports no numba (issue #18, cold start).
"""

from __future__ import annotations

#: Indices into ``g``: grid origin and spacing, container floor, half bucket width, half
#: cell, cell area, the cut window's pad; repose steps along x and y, the settled
#: tolerance, the grid's xy bounds (:meth:`~.soil.GridSpec.contains_xy`).
G_X0, G_Y0, G_DX, G_DY, G_FLOOR, G_HALF_W, G_HALF_CELL, G_AREA, G_PAD_CUT = range(9)
G_MAX_X, G_MAX_Y, G_TOL, G_X_LO, G_X_HI, G_Y_LO, G_Y_HI = range(9, 16)
N_PARAMS = 16

#: Longest run of numpy's pairwise sum done in one block (longer runs it splits
#: recursively, which :func:`~.soil_kernels.profile_bins` does not: wider bins are left
#: to numpy).
PAIRWISE_BLOCK = 128
