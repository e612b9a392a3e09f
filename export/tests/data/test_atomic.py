"""s2m.data.atomic.write_atomic: readers see the old file or folder, or the complete new one."""

import pytest

from s2m.data.atomic import part_path, write_atomic


def test_file_is_replaced_only_when_complete(tmp_path):
    p = tmp_path / "a.json"
    p.write_text("old")
    assert write_atomic(p, lambda tmp: tmp.write_text("new")) == 3
    assert p.read_text() == "new" and not part_path(p).exists()

    def broken(tmp):
        tmp.write_text("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        write_atomic(p, broken)
    assert p.read_text() == "new" and not part_path(p).exists()


def test_folder_replaces_folder_and_stale_part_is_cleared(tmp_path):
    out = tmp_path / "session"
    out.mkdir()
    (out / "old.txt").write_text("x")
    part_path(out).mkdir()
    (part_path(out) / "stale").write_text("left by a crash")

    def write(tmp):
        tmp.mkdir()
        (tmp / "new.txt").write_text("y")

    write_atomic(out, write)
    assert sorted(f.name for f in out.iterdir()) == ["new.txt"] and not part_path(out).exists()
    with pytest.raises(FileNotFoundError, match="wrote nothing"):
        write_atomic(tmp_path / "b", lambda tmp: None)
