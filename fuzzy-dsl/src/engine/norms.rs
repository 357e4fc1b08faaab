//! T-norms, S-norms and hedges, as fuzzylite 6 computes them.
