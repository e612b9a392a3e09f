"""The corpus's cast: every voice speaks, the same bytes in every process, casts as asked, clear errors."""

import subprocess
import sys

import numpy as np
import pytest

from s2m.data import engines, voices

SR = 16000
LINE = "Well, I think we could take the early train instead."


def test_casts_have_three_distinct_voices_of_their_genders():
    for seed in range(40):
        for cast in voices.CASTS:
            c = voices.pick(np.random.default_rng(seed), cast)
            assert len({(v["engine"], v["voice"]) for v in c}) == 3
            genders = {v["gender"] for v in c}
            assert genders == ({"male", "female"} if cast == "mixed" else {cast})
            assert all(-2 <= v["semitones"] <= 2 and 0.9 <= v["tempo"] <= 1.12 for v in c)
    engines_used = {v["engine"] for s in range(40) for v in voices.pick(np.random.default_rng(s), "male")}
    assert engines_used == {"espeak", "flite", "festival", "piper"}


def test_an_unknown_cast_is_refused():
    with pytest.raises(ValueError, match="cast must be one of male, female, mixed"):
        voices.pick(np.random.default_rng(0), "children")


@pytest.mark.heavy
def test_every_voice_besides_espeak_speaks():
    """Each catalogue voice of Flite, Festival and Piper, through Speakers: speech-like 16 kHz audio of about the
    line's length (≈ 2–4.5 s), with its pitch and tempo applied."""
    cast = [
        {"engine": e, "voice": v, "gender": g, "semitones": 1.0, "tempo": 1.05, "gain_db": 0.0}
        for e, v, g, _ in voices.CATALOGUE
        if e != "espeak"
    ]
    with voices.Speakers(cast, seed=3) as sp:
        for q, v in enumerate(cast):
            y = sp.say(q, LINE)
            assert y.dtype == np.float32 and 1.8 * SR < y.size < 4.5 * SR, (v["voice"], y.size / SR)
            rms = np.sqrt(np.mean(y.astype(np.float64) ** 2))
            assert 0.01 < rms < 0.7 and np.abs(y).max() <= 1.0, (v["voice"], rms)


_SPEAK_ALL = (
    "import hashlib; from s2m.data import voices\n"
    "cast = [dict(engine='flite', voice='slt', semitones=-1.0, tempo=1.1), dict(engine='festival',"
    " voice='cmu_us_slt_arctic_hts', semitones=0.5, tempo=0.95), dict(engine='piper', voice='en_US-joe-medium',"
    " semitones=0.0, tempo=1.0), dict(engine='espeak', voice='en-us+f3', rate=170, pitch=65, range=60)]\n"
    "with voices.Speakers(cast, seed=5) as sp:\n"
    f"    ys = [sp.say(q, {LINE!r}) for q in (0, 1, 2, 2, 3)]\n"
    "print(hashlib.sha256(b''.join(y.tobytes() for y in ys)).hexdigest())\n"
)


@pytest.mark.heavy
def test_every_engine_gives_the_same_bytes_in_every_process():
    """Two fresh processes speak the same lines (Piper twice in a row: its seeded noise goes on) to the byte."""
    outs = [
        subprocess.run([sys.executable, "-c", _SPEAK_ALL], capture_output=True, text=True, check=True).stdout
        for _ in range(2)
    ]
    assert outs[0] == outs[1] and len(outs[0].strip()) == 64


def test_a_missing_engine_names_the_packages_to_install(monkeypatch):
    monkeypatch.setattr(engines.shutil, "which", lambda _: None)
    with pytest.raises(engines.EngineMissing, match=r"apt-get install flite=2\.2-5 .*festvox-us-slt-hts="):
        engines.flite("Hello.", "slt")
    with pytest.raises(ValueError, match="Flite has no voice 'bob'"):
        engines.flite("Hello.", "bob")


def test_festival_reads_quotes_and_backslashes_as_text():
    """The text goes into a Scheme string: quotes and backslashes escaped (a syntax error would write no audio)."""
    y, sr = engines.festival('She said "no" \\ twice.', "kal_diphone")
    assert sr == SR and y.size > 0.8 * SR and np.abs(y).max() > 0.05


def test_an_engine_that_writes_nothing_is_an_error_not_silence(monkeypatch):
    """Festival exits 0 after a Scheme error (here: a voice it lacks); the missing audio is reported."""
    monkeypatch.setattr(engines, "FESTIVAL_VOICES", (*engines.FESTIVAL_VOICES, "no_such_voice"))
    with pytest.raises(RuntimeError, match=r"Festival \(no_such_voice\) wrote no audio"):
        engines.festival("Hello.", "no_such_voice")


@pytest.mark.heavy
def test_a_piper_helper_that_dies_is_reported():
    with engines.Piper(seed=1) as p:
        p.speak("One.")
        p._p.kill()
        p._p.wait()
        with pytest.raises(RuntimeError, match=r"the Piper helper \(s2m/data/piper-wasm.mjs\)"):
            p.speak("Two.")
