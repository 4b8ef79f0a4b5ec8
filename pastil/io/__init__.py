"""Private: how pastil's data lies in files. Read and write through :mod:`pastil.dataset`, the public face of these
modules; a module here may change its name or shape without notice.

- :mod:`~pastil.io.schema`: the run file's layout (schema version, dataset names, units);
- :mod:`~pastil.io.writer`: a run record into that layout, atomically;
- :mod:`~pastil.io.readers`: the checks every reader makes, the whole run and its parts;
- :mod:`~pastil.io.studies`: the appendix studies' files;
- :mod:`~pastil.io.frames`: tidy pandas tables over many run files;
- :mod:`~pastil.io.inspect`: what ``pastil inspect`` says, as text and as JSON;
- :mod:`~pastil.io.consistency`: which settings depart from a profile, and the refusal of mixed configurations;
- :mod:`~pastil.io.provenance`: the stamp on every file and the atomic HDF5 write;
- :mod:`~pastil.io.manifest`: a sweep directory's index and its failures file;
- :mod:`~pastil.io.datafolder`: what a folder of pastil data holds.
"""
