//! The UAV swarm: graphs, pinning formation control, impulsive tracking, Theorem 1–2 checks.
