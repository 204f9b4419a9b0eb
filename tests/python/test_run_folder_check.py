"""uavrelay.check_run_folder: another writer first, then the folder's content,
as `uavrelay train` checks before it builds anything."""
import os

import pytest

import uavrelay
from uavrelay import _core


def test_a_new_folder_and_an_absent_one_pass(tmp_path):
    assert uavrelay.check_run_folder(tmp_path / "absent") == tmp_path / "absent"
    assert not (tmp_path / "absent").exists()  # the check creates nothing
    (tmp_path / "empty").mkdir()
    assert uavrelay.check_run_folder(str(tmp_path / "empty")) == tmp_path / "empty"
    assert os.listdir(tmp_path / "empty") == []  # the probe's lock file is gone


def test_the_content_is_judged(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    with pytest.raises(uavrelay.RunFolderError, match="resume: .* holds no checkpoint.bin") as e:
        uavrelay.check_run_folder(run, resume=True)
    assert (e.value.kind, e.value.field, e.value.path) == ("no_checkpoint", "resume", run)
    (run / "checkpoint.bin").write_bytes(b"x")
    with pytest.raises(ValueError, match="already holds a run .*resume=True") as e:
        uavrelay.check_run_folder(run)
    assert (e.value.kind, e.value.field) == ("holds_run", "out")
    assert uavrelay.check_run_folder(run, resume=True) == run
    file = tmp_path / "file"
    file.write_text("")
    with pytest.raises(uavrelay.RunFolderError, match="exists and is not a directory") as e:
        uavrelay.check_run_folder(file)
    assert e.value.kind == "not_a_directory"


def test_another_writer_is_named_before_the_content(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "checkpoint.bin").write_bytes(b"x")  # would be "holds a run" without the holder
    with _core.FolderLock(run, command="the holder"):
        with pytest.raises(uavrelay.FolderBusyError, match="command: the holder"):
            uavrelay.check_run_folder(run)
    with pytest.raises(uavrelay.RunFolderError, match="already holds a run"):
        uavrelay.check_run_folder(run)
