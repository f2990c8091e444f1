"""The figures of a run: the paper's and the run's own (figures), and those of the estimated
loop (estimation). They read results; no layer below imports them.
"""
