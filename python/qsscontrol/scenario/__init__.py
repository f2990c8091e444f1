"""A scenario and its file: the layout of the tables (schema), the Python `Scenario` (scenario),
the TOML reader and writer (files), the estimation tables (estimation) and the checks that
name a key (validation).

Below the results, the runner and the studies, which all take a Scenario; above the
controllers (qsscontrol.control), whose MPC configuration checks a file's [controller.mpc]
table. The names are imported from the modules (`qsscontrol.scenario.scenario.Scenario`, or
`qsscontrol.Scenario`), so that importing one module loads no other.
"""
