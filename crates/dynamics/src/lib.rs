//! Generic ODE/SDE integration with impulsive jumps (RK4, Dormand–Prince RK45, Euler–Maruyama).
