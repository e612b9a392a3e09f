"""The note image every trial shows over its pair: an attention check's says, in drawn text, which answer to give;
every other trial's is transparent. The instruction travels only as pixels, so a script that reads the study's API
(its JSON, its URLs, the sizes of its files) cannot tell which answer a check expects, nor which trial is a check
by a file's size: every note is a PNG of the same dimensions and the same byte length (an ancillary chunk pads it).
The drawing varies per trial (phrasing, size, place, colour), seeded by the trial's note token, so the same trial
always gets the same image and no two checks share one. Reading the drawn text (OCR) is outside what this defends
(docs/study.md, threat model)."""

from __future__ import annotations

import functools
import io
import random
import struct
import zlib

from PIL import Image, ImageDraw, ImageFont

from s2m.study.spec import study_contract

SIZE = (720, 120)  # pixels: the note's box over each stage (web/study/study.css .note)
BYTES = 24_000  # every note's PNG is exactly this long
PHRASES = (
    "Attention check: for this page, please answer “{label}”.",
    "Attention check: please choose “{label}” on this page.",
    "This page checks your attention: answer “{label}”.",
    "To show you are watching, answer “{label}” here.",
)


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


def _draw(text: str, rng: random.Random) -> Image.Image:
    img = Image.new("RGBA", SIZE, (0, 0, 0, 0))
    d = ImageDraw.Draw(img)
    font = ImageFont.load_default(size=rng.randint(24, 30))
    left, top, right, bottom = d.textbbox((0, 0), text, font=font)
    w, h = right - left, bottom - top
    x = rng.randint(12, max(12, SIZE[0] - w - 12))
    y = rng.randint(10, max(10, SIZE[1] - h - 10))
    yellow = (242, 194 + rng.randint(-14, 14), 48 + rng.randint(-20, 20), 255)
    d.rounded_rectangle((x - 12, y - 10, x + w + 12, y + h + 12), radius=6, fill=yellow)
    d.text((x - left, y - top), text, font=font, fill=(17, 17, 17, 255))
    return img


@functools.lru_cache(maxsize=4096)
def note_png(seed: str, expect: str | None) -> bytes:
    """The note of one trial: expect 'left' or 'right' for an attention check (its instruction drawn), None for
    any other trial (transparent); seed is the trial's note token."""
    rng = random.Random(seed)
    if expect is None:
        img = Image.new("RGBA", SIZE, (0, 0, 0, 0))
    else:
        label = study_contract()["scaleLabels"][expect]
        img = _draw(rng.choice(PHRASES).format(label=label), rng)
    out = io.BytesIO()
    img.save(out, format="PNG", optimize=True)
    return padded(out.getvalue(), rng)
