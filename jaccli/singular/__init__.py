"""Singularities: measures at configurations, a search over the joint space, and maps.

Everything works on the selected rows of the geometric Jacobian (``rows``: indices into
``[vx vy vz wx wy wz]`` or their names, in any order, used in that order; see
:mod:`jaccli.rows`), ``J_s`` of shape (N, r, n), and its
singular value decomposition ``J_s = U Σ Vᵀ`` with ``σ_1 ≥ … ≥ σ_k``, ``k = min(r, n)``
(``np.linalg.svd`` on the whole stack). One module per form the data takes:

* :mod:`.measure`: :func:`measures`: singular values, rank, det, Yoshikawa
  manipulability, condition number, what is lost (directions and null motions) and
  aligned wrist axes, for a batch ``Q`` of shape (N, n);
* :mod:`.families`: :func:`search`: singular configurations inside the joint limits,
  grouped into families described as conditions on joints (``q2 = 0``,
  ``cos(q3) + 0.047·sin(q3) = 0``);
* :mod:`.grid`: :func:`grid_map`: σ_k (or |det J_s| when square) over a grid of two
  joints, the singular set on it (whole lines, singular points, det J_s = 0 between
  points), and its picture.

Tolerance: ``σ_i`` counts towards the rank when ``σ_i > tol · σ_1`` (``tol`` is relative,
:data:`DEFAULT_TOL`); a configuration is singular when the rank is below ``k``.
"""

from __future__ import annotations

from .families import MAX_SEARCH_JOINTS, Family, SearchResult, SearchTooLarge, search, value_text
from .grid import GridMap, between_lines, det_zero_curves, grid_map, lines_text, map_figure, plot_map, sign_changes, zero_lines
from .measure import (DEFAULT_TOL, ROW_NAMES, Measures, aligned_wrist_axes, combination, joint_ranges,
                      length_scale, measures, row_indices, selected_jacobian)

__all__ = ["DEFAULT_TOL", "MAX_SEARCH_JOINTS", "Family", "GridMap", "Measures", "ROW_NAMES", "SearchResult",
           "SearchTooLarge", "aligned_wrist_axes", "between_lines", "combination", "det_zero_curves", "grid_map",
           "joint_ranges", "length_scale", "lines_text", "map_figure", "measures", "plot_map", "row_indices", "search",
           "selected_jacobian", "sign_changes", "value_text", "zero_lines"]
