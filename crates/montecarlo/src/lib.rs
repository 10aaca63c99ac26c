//! Monte Carlo engine: drops, CoMP schemes, SIR, estimators and a deterministic parallel runner.
