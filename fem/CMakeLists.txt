# fem: deal.II finite-element module (filled by the FEM issue).
