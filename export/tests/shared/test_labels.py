"""s2m.shared.labels against the shared vector tests/vectors/labels.json (labels.test.ts runs the same cases)."""

import json

import pytest

from s2m import paths
from s2m.shared.labels import LabelError, format_audacity, format_csv, parse_labels, read_labels

VECTOR = json.loads((paths.vectors() / "labels.json").read_text(encoding="utf-8"))
MAX_MESSAGE = 260  # an error message stays short: a quoted excerpt is at most 40 characters


@pytest.mark.parametrize("case", VECTOR["read"], ids=[c["name"] for c in VECTOR["read"]])
def test_read_vector(case):
    if "segments" in case:
        got = parse_labels(case["text"], "labels.txt", case.get("duration"))
        assert [list(s) for s in got] == case["segments"]
        assert all(type(w) is int for _, _, w in got)
        return
    with pytest.raises(LabelError) as e:
        parse_labels(case["text"], "labels.txt", case.get("duration"))
    want = case["error"]
    assert (e.value.code, e.value.line) == (want["code"], want["line"]), str(e.value)
    msg = str(e.value)
    assert msg.startswith("labels.txt"), msg
    if want["line"] is not None:
        assert f"line {want['line']}:" in msg
    assert want.get("message", "") in msg
    assert len(msg) <= MAX_MESSAGE, msg


@pytest.mark.parametrize("case", VECTOR["write"], ids=[c["name"] for c in VECTOR["write"]])
def test_write_vector(case):
    segs = [tuple(s) for s in case["segments"]]
    assert format_audacity(segs) == case["audacity"]
    assert format_csv(segs) == case["csv"]
    if segs:  # what the writers give, the reader reads back (times rounded to the microsecond)
        for text in (case["audacity"], case["csv"]):
            back = parse_labels(text)
            want = sorted(segs, key=lambda s: (s[0], s[2]))
            assert [w for _, _, w in back] == [w for _, _, w in want]
            assert max(abs(x - y) for s, t in zip(back, want, strict=True) for x, y in zip(s, t, strict=True)) <= 1e-6


def test_read_labels_names_the_file_and_refuses_binary(tmp_path):
    p = tmp_path / "take1.txt"
    p.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 4)
    with pytest.raises(LabelError, match=r"take1.txt is not a text label file") as e:
        read_labels(p)
    assert e.value.code == "not-text" and len(str(e.value)) < MAX_MESSAGE
    p.write_text("1\t2\tP1\n2\t3\t0\n")
    with pytest.raises(LabelError, match=r"take1.txt, line 2: .*count from 1"):
        read_labels(p)
    p.write_text("1\t2\tP1\n2\t3\tP2\n")
    assert read_labels(p, duration=3.0) == [(1.0, 2.0, 0), (2.0, 3.0, 1)]


def test_generate_cli_names_the_label_file_and_line(tmp_path, capsys):
    """python -m s2m.shared.generate with a bad marking: a message naming the file and line, exit 2 (not a
    traceback, and 0/1/2 Audacity labels are refused, not merged as P1 and P2)."""
    import numpy as np
    import soundfile as sf

    from s2m.shared import generate
    from s2m.shared.contracts import SR

    sf.write(tmp_path / "a.wav", np.zeros(2 * SR, np.float32), SR)
    (tmp_path / "m.txt").write_text("0\t1\t0\n1\t2\t1\n")
    assert (
        generate.main([str(tmp_path / "a.wav"), "--marking", str(tmp_path / "m.txt"), "-o", str(tmp_path / "o")]) == 2
    )
    out = capsys.readouterr().err
    assert "m.txt, line 1: " in out and "count from 1" in out and not (tmp_path / "o.npy").exists()
    (tmp_path / "m.txt").write_text("0\t1\tP1\n1\t9\tP2\n")  # past the end of the 2-s recording
    assert (
        generate.main([str(tmp_path / "a.wav"), "--marking", str(tmp_path / "m.txt"), "-o", str(tmp_path / "o")]) == 2
    )
    assert "m.txt, line 2: ends at 9.00 s, past the end of the audio (2.00 s)" in capsys.readouterr().err
    (tmp_path / "m.txt").write_text("0\t1\tP1\n1\t2\tP4\n")  # a fourth person for a three-person model
    assert (
        generate.main([str(tmp_path / "a.wav"), "--marking", str(tmp_path / "m.txt"), "-o", str(tmp_path / "o")]) == 2
    )
    err = capsys.readouterr().err
    assert "m.txt: the marking names 4 people (up to P4), but the model s2m-conv-gan animates 3" in err, err
    assert not (tmp_path / "o.npy").exists()
