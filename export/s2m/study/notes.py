"""The note image every trial shows over its pair: an attention check's says, in drawn text, which answer to give;
every other trial's is transparent. The instruction travels only as pixels, so a script that reads the study's API
(its JSON, its URLs, its headers, the bytes of its files without decoding the image) cannot tell a check from a
pair nor learn the answer:
- every note is the same PNG structure: 720 × 100 grey-with-alpha pixels stored uncompressed (the IDAT chunks'
  lengths depend on the size only), padded to exactly BYTES by an ancillary chunk of random bytes;
- a check's box has one size whatever its wording, and the answer's label sits in a slot as wide as the widest
  label, so the drawn text spans the same pixels for Left as for Right (the phrasing, text size and place vary per
  trial, seeded by the trial's note token: the same trial always gets the same image);
- a pair's note is drawn the same way, with no ink, and discarded, so that it takes about as long to serve.
Decoding the image and reading its glyphs (template matching, OCR) is outside what this defends (docs/study.md,
threat model)."""

from __future__ import annotations

import functools
import io
import random
import struct
import zlib

from PIL import Image, ImageDraw, ImageFont

from s2m.study.spec import study_contract

SIZE = (720, 100)  # pixels: the note's box over each stage (web/study/study.css .note)
BOX = (680, 64)  # the drawn box of a check, the same for every wording
BYTES = 150_000  # every note's PNG is exactly this long (uncompressed LA pixels: 144,100 bytes, and the chunks)
PHRASES = (  # (before the answer's label, after it)
    ("Attention check: for this page, please answer “", "”."),
    ("Attention check: please choose “", "” on this page."),
    ("This page checks your attention: answer “", "”."),
    ("To show you are watching, answer “", "” here."),
)
SIDES = ("left", "right")


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def padded(png: bytes, rng: random.Random, length: int = BYTES) -> bytes:
    """png grown to exactly `length` bytes by a private ancillary chunk of random bytes before IEND (decoders skip
    it; the image is unchanged)."""
    room = length - len(png) - 12  # a chunk's length, type and CRC
    if room < 0:
        raise ValueError(f"a note image of {len(png)} bytes does not fit {length}")
    end = png.rindex(b"IEND") - 4
    return png[:end] + _chunk(b"prVt", rng.randbytes(room)) + png[end:]


def _draw(phrase: tuple[str, str], label: str, rng: random.Random, ink: int) -> Image.Image:
    """The note: the fixed box at a random place, the phrase at a random size with the label centred in a slot as
    wide as the widest label."""
    img = Image.new("LA", SIZE, (0, 0))
    d = ImageDraw.Draw(img)
    font = ImageFont.load_default(size=rng.randint(20, 25))
    labels = [study_contract()["scaleLabels"][s] for s in SIDES]
    slot = max(d.textlength(t, font=font) for t in labels)
    before, after = phrase
    width = d.textlength(before, font=font) + slot + d.textlength(after, font=font)
    bx = rng.randint(4, SIZE[0] - BOX[0] - 4)
    by = rng.randint(4, SIZE[1] - BOX[1] - 4)
    d.rounded_rectangle((bx, by, bx + BOX[0], by + BOX[1]), radius=6, fill=(rng.randint(225, 240), ink))
    x = bx + rng.randint(8, max(8, int(BOX[0] - width) - 8))
    y = by + BOX[1] // 2
    d.text((x, y), before, font=font, fill=(20, ink), anchor="lm")
    x += d.textlength(before, font=font)
    d.text((x + slot / 2, y), label, font=font, fill=(20, ink), anchor="mm")
    d.text((x + slot, y), after, font=font, fill=(20, ink), anchor="lm")
    return img


@functools.lru_cache(maxsize=64)  # 10 MB at most
def note_png(seed: str, expect: str | None) -> bytes:
    """The note of one trial: expect 'left' or 'right' for an attention check (its instruction drawn), None for
    any other trial (transparent); seed is the trial's note token."""
    rng = random.Random(seed)
    label = study_contract()["scaleLabels"][expect or rng.choice(SIDES)]
    img = _draw(rng.choice(PHRASES), label, rng, 255 if expect else 0)
    if expect is None:
        img = Image.new("LA", SIZE, (0, 0))  # drawn for the time it takes, then nothing of it kept
    out = io.BytesIO()
    img.save(out, format="PNG", compress_level=0)
    return padded(out.getvalue(), rng)
