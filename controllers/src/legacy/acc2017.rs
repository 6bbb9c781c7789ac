//! The ACC 2017 smoothing MPC's LP, as coded (§6.2 of the original-model spec).
