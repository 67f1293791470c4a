//! ODE and index-1 DAE integrators (being written).
