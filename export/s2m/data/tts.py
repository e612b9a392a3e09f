"""Speech synthesis with eSpeak NG (the library and voices shipped by the PyPI
package espeakng-loader), through ctypes. Used by the synthetic corpus and the
test vectors: real synthesized speech, deterministic for the same inputs.
"""

from __future__ import annotations

import ctypes
import threading

import numpy as np

_AUDIO_OUTPUT_SYNCHRONOUS = 2
_POS_CHARACTER = 1
_ESPEAK_CHARS_UTF8 = 1
_RATE, _VOLUME, _PITCH, _RANGE = 1, 2, 3, 4

_CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int, ctypes.c_void_p)
_lock = threading.Lock()
_lib = None
_rate = 0
_chunks: list[np.ndarray] = []
_spoke = False  # set once this process has synthesized (its eSpeak state is no longer the initial one)


@_CALLBACK
def _collect(wav, n, _events):
    if n > 0 and wav:
        _chunks.append(np.ctypeslib.as_array(wav, shape=(n,)).copy())
    return 0


def _load():
    global _lib, _rate
    if _lib is not None:
        return _lib
    import espeakng_loader

    lib = ctypes.CDLL(espeakng_loader.get_library_path())
    lib.espeak_Initialize.restype = ctypes.c_int
    lib.espeak_Initialize.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_char_p, ctypes.c_int]
    rate = lib.espeak_Initialize(_AUDIO_OUTPUT_SYNCHRONOUS, 0, espeakng_loader.get_data_path().encode(), 0)
    if rate <= 0:
        raise RuntimeError("eSpeak NG failed to initialise (espeakng-loader's data folder unreadable?)")
    lib.espeak_SetSynthCallback(_collect)
    lib.espeak_ng_SetRandSeed.argtypes = [ctypes.c_long]
    lib.espeak_SetVoiceByName.argtypes = [ctypes.c_char_p]
    lib.espeak_SetParameter.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int]
    lib.espeak_Synth.argtypes = [
        ctypes.c_char_p,
        ctypes.c_size_t,
        ctypes.c_uint,
        ctypes.c_int,
        ctypes.c_uint,
        ctypes.c_uint,
        ctypes.c_void_p,
        ctypes.c_void_p,
    ]
    _lib, _rate = lib, rate
    return lib


def sample_rate() -> int:
    _load()
    return _rate


def synthesize(
    text: str, voice: str = "en-us", rate_wpm: int = 165, pitch: int = 50, pitch_range: int = 50
) -> tuple[np.ndarray, int]:
    """Text → (float32 samples in [-1, 1], sample rate). voice: an eSpeak name such as 'en-us+m3'."""
    global _spoke
    with _lock:
        lib = _load()
        _spoke = True
        # eSpeak NG seeds its own noise generator (the breath of the female variants) from time(NULL) when it
        # initialises, and older builds use libc's rand(): reseed both before every utterance, so the samples
        # depend on the arguments only, in any process, on any day.
        lib.espeak_ng_SetRandSeed(1)
        ctypes.CDLL(None).srand(1)
        if lib.espeak_SetVoiceByName(voice.encode()) != 0:
            raise ValueError(f"eSpeak NG has no voice {voice!r}")
        lib.espeak_SetParameter(_RATE, int(rate_wpm), 0)
        lib.espeak_SetParameter(_PITCH, int(pitch), 0)
        lib.espeak_SetParameter(_RANGE, int(pitch_range), 0)
        lib.espeak_SetParameter(_VOLUME, 100, 0)
        _chunks.clear()
        data = text.encode("utf-8") + b"\0"
        err = lib.espeak_Synth(data, len(data), 0, _POS_CHARACTER, 0, _ESPEAK_CHARS_UTF8, None, None)
        if err != 0:
            raise RuntimeError(f"eSpeak NG synthesis failed (error {err})")
        lib.espeak_Synchronize()
        pcm = np.concatenate(_chunks) if _chunks else np.zeros(0, np.int16)
        _chunks.clear()
    return (pcm.astype(np.float32) / 32768.0), _rate


def _fresh(args):
    return synthesize(*args)


def synthesize_isolated(
    text: str, voice: str = "en-us", rate_wpm: int = 165, pitch: int = 50, pitch_range: int = 50
) -> tuple[np.ndarray, int]:
    """synthesize() in a child forked from a process whose eSpeak NG was initialised but has never spoken.

    eSpeak NG keeps state between calls (the voice before changes the next utterance), so a corpus synthesized
    in one process depends on the order of its utterances. Each fork starts from the same pristine state, so
    within one process the samples depend on the arguments only, at a fork's cost (~ms) instead of a spawn's.
    With the noise generator reseeded per utterance (synthesize()), every voice, male and female, gives the same
    bytes in every process (test_corpus.py). POSIX only; the caller must not have called
    synthesize() itself in this process.
    """
    import os

    if _spoke:
        raise RuntimeError(
            "synthesize_isolated: this process already used eSpeak NG directly; its state is no longer pristine"
        )
    _load()
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # child: speak once, send the int16 samples, exit without running the parent's cleanup
        code = 0
        try:
            os.close(r)
            try:
                y, _ = synthesize(text, voice, rate_wpm, pitch, pitch_range)
                data = np.round(y * 32768.0).astype("<i2").tobytes()
            except Exception as e:  # the parent raises it with the child's message
                data, code = str(e).encode(), 3
            with os.fdopen(w, "wb") as fh:
                fh.write(len(data).to_bytes(8, "little") + data)
        except BaseException:
            code = 1
        os._exit(code)
    os.close(w)
    with os.fdopen(r, "rb") as fh:
        buf = fh.read()
    _, status = os.waitpid(pid, 0)
    n = int.from_bytes(buf[:8], "little") if len(buf) >= 8 else -1
    if os.waitstatus_to_exitcode(status) == 3:
        raise ValueError(buf[8:].decode(errors="replace"))
    if status != 0 or n != len(buf) - 8:
        raise RuntimeError(f"eSpeak NG failed in the isolated child for voice {voice!r} (status {status})")
    return np.frombuffer(buf[8:], "<i2").astype(np.float32) / 32768.0, _rate


def synthesize_fresh(
    text: str, voice: str = "en-us", rate_wpm: int = 165, pitch: int = 50, pitch_range: int = 50
) -> tuple[np.ndarray, int]:
    """synthesize() in a new process: eSpeak NG keeps state between calls (a second call with another voice can
    differ from run to run), and a fresh process makes the result depend on the arguments only."""
    import multiprocessing as mp

    with mp.get_context("spawn").Pool(1) as pool:
        return pool.apply(_fresh, ((text, voice, rate_wpm, pitch, pitch_range),))
