"""The ground floor: helpers that know nothing of pastil's science, used by every layer above.

- :mod:`~pastil._util.writing`: the one way pastil writes a file (atomic, with a rescue folder);
- :mod:`~pastil._util.progress`: the progress bars of the long commands;
- :mod:`~pastil._util.threads`: one BLAS thread in pastil's own processes.
"""
