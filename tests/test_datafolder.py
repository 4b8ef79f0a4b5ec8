"""What a data folder holds (pastil.io.datafolder.find_data): runs and studies told apart by opening them, a nested
sweep left out whole, a bad file named, the runs a manifest lists without a file counted."""

import numpy as np

from pastil.dataset import write_run, write_study
from pastil.io import manifest
from pastil.io.datafolder import find_data
from test_dataset import synthetic_run


def test_a_folder_is_sorted_into_runs_studies_skipped_and_missing(tmp_path):
    run = write_run(tmp_path / "runs" / "push_ha-pastil_default_seed000.h5", synthetic_run(seed=0))
    study = write_study(tmp_path / "studies" / "impulse.h5", {"study": "impulse"}, {"x": np.arange(3.0)},
                        schema_version=1)
    (tmp_path / "runs" / "broken.h5").write_bytes(b"not hdf5")
    nested = tmp_path / "profile-thesis"
    write_run(nested / "runs" / "push_ha-pastil_default_seed000.h5", synthetic_run(seed=0))
    manifest.save(nested, manifest.new({}, []))
    listed = [{"key": str(k), "file": f"runs/{name}"} for k, name in
              enumerate(["push_ha-pastil_default_seed000.h5", "push_ha-pastil_default_seed001.h5"])]
    manifest.save(tmp_path, manifest.new({}, listed))

    data = find_data(tmp_path)
    assert data.runs == (run,) and data.studies == (study,)  # the nested sweep's run is not among them
    assert data.nested_sweeps == (nested,)
    assert len(data.skipped) == 1 and "broken.h5" in data.skipped[0]
    assert data.missing == ("runs/push_ha-pastil_default_seed001.h5",) and data.sweep_runs == 2


def test_a_folder_without_pastil_files_is_empty_and_outside_a_sweep_lists_nothing_missing(tmp_path):
    (tmp_path / "notes.h5").write_bytes(b"")
    data = find_data(tmp_path)
    assert data.runs == data.studies == () and data.missing == () and data.sweep_runs == 0
    assert len(data.skipped) == 1
