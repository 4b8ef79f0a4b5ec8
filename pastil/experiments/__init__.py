"""Grids of ordinary runs, read the same way as one: sweeps (:mod:`~pastil.experiments.sweep`), the tuning of the
learners' rates (:mod:`~pastil.experiments.tuning`), the one-factor attribution
(:mod:`~pastil.experiments.attribution`) and the whole reproduction (:mod:`~pastil.experiments.reproduce`)."""
