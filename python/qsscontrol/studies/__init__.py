"""Many runs side by side: controllers compared on one scenario (comparison, its pass/fail
rules in comparison_metrics) and parameter sweeps (sweeps, their spec files in sweep_spec).

The modules are named apart from the public functions `qsscontrol.compare` and
`qsscontrol.sweep`, so that a function and a module never share a name in the package.
"""
