"""experiments.archive: an experiment folder packed into NAME.csv.gz + NAME.json.gz
unpacks byte for byte, and the analysis and the report read the archive as they
read the folder (docs/reproduction.md, "Archive format")."""
import gzip
import os
import shutil

import pandas as pd
import pytest

import uavrelay
from uavrelay import analysis as ua
from uavrelay import cli
from uavrelay.experiments import archive

# The tiny experiment plans a failed and an unfinished run on purpose.
pytestmark = [pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents"),
              pytest.mark.filterwarnings("ignore::uavrelay.analysis.ExperimentWarning")]


@pytest.fixture(scope="module")
def folder(tmp_path_factory, repo_root):
    """The shared tiny experiment (2 variants x 2 seeds, a failed and an unfinished
    run) without its checkpoints, as docs/results keeps sweeps, with its baselines."""
    from experiment_fixture import shared_experiment

    src = shared_experiment(tmp_path_factory, repo_root)
    out = tmp_path_factory.mktemp("folder") / "tiny"
    shutil.copytree(src, out, ignore=shutil.ignore_patterns("checkpoint.bin", ".*", "report"))
    ua.run_baselines(out)
    return out


@pytest.fixture(scope="module")
def packed(folder, tmp_path_factory):
    path = tmp_path_factory.mktemp("archive") / "tiny.csv.gz"
    done = archive.pack(folder, path)
    assert done["runs"] == 6 and done["experiments"] == 1  # 4 finished, failed, unfinished
    return path


def _tree(root):
    return {os.path.relpath(os.path.join(d, f), root): open(os.path.join(d, f), "rb").read()
            for d, _, files in os.walk(root) for f in files}


def test_unpack_gives_the_folder_back_byte_for_byte(folder, packed, tmp_path):
    assert archive.unpack(packed, tmp_path / "back") == 6
    before, after = _tree(folder), _tree(tmp_path / "back")
    assert sorted(after) == sorted(before)
    assert "runs/td3/seed-0/episodes.csv" in after and "baselines.json" in after
    assert [k for k in before if before[k] != after[k]] == []
    assert os.path.isdir(tmp_path / "back" / "runs" / "etd3-no_per" / "seed-1")  # empty, kept


def test_the_same_folder_packs_to_the_same_bytes(folder, packed, tmp_path):
    again = tmp_path / "again.csv.gz"
    archive.pack(folder, again)
    for a, b in ((packed, again), (archive.index_path(packed), archive.index_path(again))):
        assert open(a, "rb").read() == open(b, "rb").read()


def test_the_csv_holds_every_runs_rows_with_its_id_columns(folder, packed):
    df = archive.open_archive(packed).episodes()
    assert list(df.columns[:4]) == ["experiment", "variant", "algorithm", "seed"]
    one = df[(df["variant"] == "etd3") & (df["seed"] == 1)].drop(columns=list(
        archive.ID_COLUMNS)).reset_index(drop=True)
    pd.testing.assert_frame_equal(one, uavrelay.read_history(folder / "runs/etd3/seed-1"))
    assert set(df["experiment"]) == {"."} and len(df) == 4 * 6


def test_the_analysis_reads_the_archive_as_the_folder(folder, packed):
    a, b = ua.list_runs(folder), ua.list_runs(packed)
    assert list(b["folder"]) == [f"{packed}/runs/{v}/seed-{s}" for v, s in
                                 zip(b["variant"], b["seed"])]
    pd.testing.assert_frame_equal(a.drop(columns="folder"), b.drop(columns="folder"))
    assert sorted(set(b["status"])) == ["done", "failed", "unfinished"]
    da, db = ua.load_experiment(folder), ua.load_experiment(packed)
    pd.testing.assert_frame_equal(da, db)
    assert da.attrs["name"] == db.attrs["name"] == "tiny"
    assert ua.read_experiment(packed) == ua.read_experiment(folder)
    ba, bb = ua.run_baselines(folder), ua.run_baselines(packed)
    pd.testing.assert_frame_equal(ba, bb)
    pd.testing.assert_frame_equal(ua.oracle_convergence(da, ba), ua.oracle_convergence(db, bb))


def test_the_report_of_the_archive_is_the_folders(folder, packed, tmp_path):
    from uavrelay import report

    texts = []
    for path, name in ((folder, "folder"), (packed, "archive")):
        out = tmp_path / name
        text = report.write_report(path, out=out, oracle_episodes=1, pca_maps=12).read_text()
        lines = [line.replace(str(path), "PATH").replace(str(out), "OUT")
                 for line in text.splitlines() if not line.startswith("Generated ")]
        texts.append(lines)
        assert (out / "learning_curves.png").is_file()
    assert texts[0] == texts[1]
    assert texts[1][0] == "# Experiment report: tiny"
    assert report.writer.default_out(packed) == packed.parent / "tiny-report"
    assert report.writer.default_out(f"{packed}/a") == packed.parent / "tiny-a-report"


def test_pack_finished_only_keeps_the_finished_runs(folder, tmp_path):
    path = tmp_path / "done.csv.gz"
    assert archive.pack(folder, path, finished_only=True)["runs"] == 4
    runs = ua.list_runs(path)
    assert list(runs["status"].value_counts().items()) == [("done", 4), ("missing", 2)]


def test_an_archive_of_several_experiments_names_each(folder, tmp_path):
    parent = tmp_path / "study"
    for name in ("a", "b"):
        shutil.copytree(folder, parent / name)
    (parent / "notes.txt").write_text("chosen: a\n")
    path = tmp_path / "study.csv.gz"
    assert archive.pack(parent, path)["experiments"] == 2
    assert [e.name for e in archive.experiments_at(path)] == ["a", "b"]
    assert archive.open_archive(path).files == {"notes.txt": "chosen: a\n"}
    pd.testing.assert_frame_equal(ua.load_experiment(f"{path}/b"), ua.load_experiment(folder))
    with pytest.raises(uavrelay.Error, match=r"holds 2 experiments \(a, b\); name one as .*/a"):
        ua.load_experiment(path)
    with pytest.raises(uavrelay.Error, match=r"/c: no such experiment in the archive \(it "
                                             r"holds: a, b\)"):
        ua.list_runs(f"{path}/c")
    archive.unpack(path, tmp_path / "back")
    assert _tree(tmp_path / "back") == _tree(parent)


def test_pack_refuses_what_would_not_unpack_as_it_was(folder, tmp_path):
    with pytest.raises(uavrelay.Error, match="not an experiment folder"):
        archive.pack(tmp_path, tmp_path / "x.csv.gz")
    with pytest.raises(ValueError, match=r"archive: expected a path ending in \.csv\.gz, got"):
        archive.pack(folder, tmp_path / "x.zip")
    copy = tmp_path / "blank"
    shutil.copytree(folder, copy)
    csv = copy / "runs" / "td3" / "seed-1" / "episodes.csv"
    csv.write_text(csv.read_text() + "\n")
    with pytest.raises(uavrelay.Error, match=r"seed-1/episodes.csv: cannot archive it "
                                             r"losslessly: an empty line"):
        archive.pack(copy, tmp_path / "blank.csv.gz")
    assert not (tmp_path / "blank.csv.gz").exists()


def test_unpack_overwrites_nothing(packed, tmp_path):
    (tmp_path / "runs" / "td3" / "seed-0").mkdir(parents=True)
    (tmp_path / "runs" / "td3" / "seed-0" / "run.json").write_text("mine")
    with pytest.raises(uavrelay.Error, match="seed-0/run.json: exists already"):
        archive.unpack(packed, tmp_path)
    assert (tmp_path / "runs" / "td3" / "seed-0" / "run.json").read_text() == "mine"
    assert not (tmp_path / "experiment.json").exists()


def test_a_damaged_or_mismatched_archive_is_named(folder, packed, tmp_path):
    with pytest.raises(uavrelay.Error, match="nothing.csv.gz: no such archive"):
        archive.open_archive(tmp_path / "nothing.csv.gz")
    shutil.copy(archive.index_path(packed), tmp_path / "t.json.gz")
    text = gzip.decompress(open(packed, "rb").read()).decode()
    lines = text.split("\n")
    fields = lines[3].split(",")
    fields[6] = fields[6][:-1] + ("1" if fields[6][-1] != "1" else "2")  # a return's last digit
    lines[3] = ",".join(fields)
    (tmp_path / "t.csv.gz").write_bytes(gzip.compress("\n".join(lines).encode()))
    exp = archive.open_archive(tmp_path / "t.csv.gz").experiment()
    with pytest.raises(uavrelay.Error, match=r"t.csv.gz/runs/.*/episodes.csv: does not match "
                                             r"the SHA-256 in .*t.json.gz"):
        [exp.episodes_bytes(k) for k in exp.run_keys()]
    (tmp_path / "t.csv.gz").write_bytes(gzip.compress("\n".join(lines[:-5]).encode()))
    with pytest.raises(uavrelay.Error, match="episode rows, .*t.json.gz lists 24; the two "
                                             "files are not one archive"):
        ua.load_experiment(tmp_path / "t.csv.gz")
    (tmp_path / "u.csv.gz").write_bytes(b"not gzip")
    shutil.copy(archive.index_path(packed), tmp_path / "u.json.gz")
    with pytest.raises(uavrelay.Error, match="u.csv.gz: not a gzip archive"):
        ua.load_experiment(tmp_path / "u.csv.gz")


def test_the_archive_command_packs_and_unpacks(folder, tmp_path, capsys):
    path = tmp_path / "c.csv.gz"
    assert cli.main(["archive", str(folder), "--out", str(path)]) == 0
    assert "(6 runs, 24 episode rows)" in capsys.readouterr().out
    assert cli.main(["archive", str(path), "--unpack", "--out", str(tmp_path / "back")]) == 0
    assert _tree(tmp_path / "back") == _tree(folder)
    assert cli.main(["archive", str(folder), "--out", str(tmp_path / "c.tar")]) == 2
    assert "--out: the archive's name must end in .csv.gz" in capsys.readouterr().err
    assert cli.main(["archive", str(path), "--unpack", "--out", str(tmp_path / "back")]) == 1
    assert cli.main(["report", str(tmp_path / "none.csv.gz")]) == 1
