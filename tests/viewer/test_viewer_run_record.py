"""Run files: a saved run loads back equal, saves are atomic, bad files are refused by name."""

import json
import zipfile

import numpy as np
import pytest

from tutelage.viewer.run_record import RunFileError, RunRecord, load_run, pose_matrix, pose_vectors


def _equal(a: RunRecord, b: RunRecord) -> None:
    assert a.header == b.header
    assert a.times == b.times and a.states == b.states
    for index in (0, len(a) // 2, -1):
        sa, sb = a.sample(index), b.sample(index)
        assert sa.poses.keys() == sb.poses.keys()
        for frame in sa.poses:
            np.testing.assert_allclose(sa.poses[frame], sb.poses[frame], atol=1e-6)
    assert [(c.time, c.jpeg, c.detections) for c in a.camera] == [(c.time, c.jpeg, c.detections) for c in b.camera]


def test_pose_vectors_round_trip():
    rng = np.random.default_rng(0)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    pose = np.eye(4)
    pose[:3, :3] = q * np.sign(np.linalg.det(q))
    pose[:3, 3] = [0.1, -0.2, 0.9]
    np.testing.assert_allclose(pose_matrix(pose_vectors(pose)[0]), pose, atol=1e-12)


def test_saved_run_loads_back_equal(tmp_path, mind_record):
    path = mind_record.save(tmp_path / "run.run.npz")
    loaded = load_run(path)
    _equal(mind_record, loaded)
    assert loaded.camera and loaded.camera[0].image().shape == (240, 320, 3)
    assert not list(tmp_path.glob(".*.tmp"))
    arrays = np.load(path)  # the arrays are plain .npz members
    assert arrays["poses"].shape == (len(mind_record), len(mind_record.header["frames"]), 7)


def test_frames_that_appear_later_are_nan_before(tmp_path):
    record = RunRecord("test", {}, rate_hz=10.0)
    record.add_sample(0.0, ["a"], np.eye(4)[None], {"log": 0})
    moved = np.eye(4)
    moved[:3, 3] = [1.0, 2.0, 3.0]
    record.add_sample(0.1, ["a", "b"], np.array([np.eye(4), moved]), {"log": 0})
    loaded = load_run(record.save(tmp_path / "r.run.npz"))
    assert set(loaded.sample(0).poses) == {"a"}
    np.testing.assert_allclose(loaded.sample(1).position("b"), [1.0, 2.0, 3.0])
    assert loaded.sample(0).position("b") is None
    assert np.isnan(loaded.series("b")[0]).all() and not np.isnan(loaded.series("b")[1]).any()
    with pytest.raises(ValueError, match="increase"):
        record.add_sample(0.1, [], np.zeros((0, 4, 4)), {})


def test_failed_save_keeps_the_old_file(tmp_path, stacking_record, monkeypatch):
    path = stacking_record.save(tmp_path / "run.run.npz")
    before = path.read_bytes()

    def fail(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr("tutelage.viewer.run_record.os.replace", fail)
    with pytest.raises(OSError, match="disk full"):
        stacking_record.save(path)
    assert path.read_bytes() == before
    assert not list(tmp_path.glob(".*.tmp"))


def _zip(path, members: dict[str, bytes]):
    with zipfile.ZipFile(path, "w") as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return path


def test_bad_files_are_refused_by_name(tmp_path, stacking_record):
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    with pytest.raises(RunFileError, match=r"notes\.txt: not a run file \(not a ZIP"):
        load_run(text)
    with pytest.raises(RunFileError, match="missing.run.npz: no such run file"):
        load_run(tmp_path / "missing.run.npz")
    foreign = _zip(tmp_path / "foreign.npz", {"x.npy": b""})
    with pytest.raises(RunFileError, match=r"foreign\.npz: not a tutelage run file \(no header\.json"):
        load_run(foreign)
    other = _zip(tmp_path / "other.zip", {"header.json": json.dumps({"format": "something.else"}).encode()})
    with pytest.raises(RunFileError, match=r"other\.zip: not a tutelage run file \(header format 'something.else'"):
        load_run(other)

    good = stacking_record.save(tmp_path / "good.run.npz")
    with zipfile.ZipFile(good) as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    header = json.loads(members["header.json"])
    future = _zip(tmp_path / "future.run.npz", {**members, "header.json": json.dumps({**header, "version": 2}).encode()})
    with pytest.raises(RunFileError, match=r"future\.run\.npz: run file version 2"):
        load_run(future)
    short = _zip(tmp_path / "short.run.npz", {**members, "states.json": b"[]"})
    with pytest.raises(RunFileError, match=r"short\.run\.npz: states\.json must be a list of \d+ objects"):
        load_run(short)
    missing = _zip(tmp_path / "part.run.npz", {k: v for k, v in members.items() if k != "poses.npy"})
    with pytest.raises(RunFileError, match=r"part\.run\.npz: run file lacks the member\(s\) \['poses\.npy'\]"):
        load_run(missing)
    truncated = tmp_path / "truncated.run.npz"
    truncated.write_bytes(good.read_bytes()[:2000])
    with pytest.raises(RunFileError, match="truncated.run.npz"):
        load_run(truncated)
