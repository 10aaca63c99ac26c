//! The stochastic-geometry model of the UAV network and its analysis (Section V of the paper).
