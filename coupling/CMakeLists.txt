# coupling: bridging-overlap DSEM/FEM coupling (filled by the coupling issue).
