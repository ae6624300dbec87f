//! Solvers (paper 2.3): explicit DEM with central differences and relaxation.
