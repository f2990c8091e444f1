"""The controllers flown in the QSS2 loop from Python: the LTV MPC (mpc), the nonlinear MPC
(nmpc), the MPC as a sampled law in the C++ loop (mpc_loop) and a controller's run as arrays
(runs).

They work on the core's `_core.Scenario` and know nothing of scenario files, so they sit
below the scenario layer: the scenario's checks use the MPC's own configuration rules.
"""
