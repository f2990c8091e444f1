"""What a run gives: the `RunResult` and its files (run_result), the estimation arrays
(estimation) and the figures of merit computed from them (analysis).

Above the scenario layer (a result keeps its scenario), below the runner that makes results
and the plots and studies that read them.
"""
