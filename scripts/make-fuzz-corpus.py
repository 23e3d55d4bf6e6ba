#!/usr/bin/env python3
"""Writes the seed corpus of the fuzz targets (fuzz/fuzz_targets/*.rs) to
tests/fixtures/corpus/<target>/. Deterministic: the same files on every run.

The WAV seeds cover every encoding and header shape the reader handles, and the broken
ones it must refuse; the model seeds are a small valid model and its broken variants;
the other targets read their bytes as parameters (see each target's doc comment), so
their seeds are short byte strings that reach the deep paths.

    python3 scripts/make-fuzz-corpus.py
"""

import json
import math
import os
import struct

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
OUT = os.path.join(ROOT, "tests", "fixtures", "corpus")
GUID_TAIL = bytes([0, 0, 0, 0, 0x10, 0, 0x80, 0, 0, 0xAA, 0, 0x38, 0x9B, 0x71])


def write(target, name, data):
    d = os.path.join(OUT, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def wav(tag, channels, rate, width, bits, data, extra=b"", data_size=None):
    fmt = struct.pack("<HHIIHH", tag, channels, rate, rate * width * channels, width * channels, bits) + extra
    size = len(data) if data_size is None else data_size
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", size) + data
    return b"RIFF" + struct.pack("<I", len(body)) + body


def extensible(valid_bits, sub_tag):
    return struct.pack("<HHI", 22, valid_bits, 3) + struct.pack("<H", sub_tag) + GUID_TAIL


def voice(n, rate, f0=140.0):
    """A crude vowel: a pulse train through two resonances, in [-0.8, 0.8]."""
    out, y1, y2, z1, z2, phase = [], 0.0, 0.0, 0.0, 0.0, 0.0
    coeffs = []
    for f, bw in ((700.0, 130.0), (1200.0, 150.0)):
        r = math.exp(-math.pi * bw / rate)
        coeffs.append((2 * r * math.cos(2 * math.pi * f / rate), -r * r))
    (a1, a2), (b1, b2) = coeffs
    for _ in range(n):
        phase += f0 / rate
        x = 1.0 if phase >= 1.0 else 0.0
        phase -= math.floor(phase)
        y = x + a1 * y1 + a2 * y2
        y2, y1 = y1, y
        z = y + b1 * z1 + b2 * z2
        z2, z1 = z1, z
        out.append(z)
    peak = max(abs(v) for v in out) or 1.0
    return [0.8 * v / peak for v in out]


def alaw(v):
    """G.711 A-law encoder of one value in [-1, 1] (the standard segment search)."""
    s = max(-32768, min(32767, int(round(v * 32767)))) >> 3
    sign = 0x80 if s >= 0 else 0
    m = s if s >= 0 else -s - 1
    if m < 32:
        code = m >> 1
    else:
        seg = min(7, m.bit_length() - 5)
        code = (seg << 4) | ((m >> seg) & 0x0F)
    return (code | sign) ^ 0x55


def mulaw(v):
    """G.711 µ-law encoder of one value in [-1, 1]."""
    s = max(-32635, min(32635, int(round(v * 32767))))
    sign = 0x80 if s < 0 else 0
    m = abs(s) + 0x84
    exp = max(0, m.bit_length() - 8)
    mant = (m >> (exp + 3)) & 0x0F
    return ~(sign | (exp << 4) | mant) & 0xFF


def wav_seeds():
    rate = 8000
    x = voice(800, rate)
    i16 = b"".join(struct.pack("<h", int(round(v * 32767))) for v in x)
    write("wav", "pcm16-mono.wav", wav(1, 1, rate, 2, 16, i16))
    write("wav", "pcm8.wav", wav(1, 1, rate, 1, 8, bytes(int(round(v * 127)) + 128 for v in x)))
    i24 = b"".join(struct.pack("<i", int(round(v * 8388607)))[:3] for v in x)
    write("wav", "pcm24.wav", wav(1, 1, rate, 3, 24, i24))
    i32 = b"".join(struct.pack("<i", int(round(v * 2147483647))) for v in x[:200])
    write("wav", "pcm32.wav", wav(1, 1, rate, 4, 32, i32))
    f32 = b"".join(struct.pack("<f", v) for v in x[:200])
    write("wav", "float32.wav", wav(3, 1, rate, 4, 32, f32))
    write("wav", "float64.wav", wav(3, 1, rate, 8, 64, b"".join(struct.pack("<d", v) for v in x[:100])))
    write("wav", "alaw.wav", wav(6, 1, rate, 1, 8, bytes(alaw(v) for v in x), struct.pack("<H", 0)))
    write("wav", "mulaw.wav", wav(7, 1, rate, 1, 8, bytes(mulaw(v) for v in x), struct.pack("<H", 0)))
    ext24in32 = b"".join(struct.pack("<i", int(round(v * 8388607)) << 8) for v in x[:200])
    write("wav", "extensible-24in32.wav", wav(0xFFFE, 1, rate, 4, 32, ext24in32, extensible(24, 1)))
    write("wav", "extensible-mulaw.wav", wav(0xFFFE, 1, rate, 1, 8, bytes(mulaw(v) for v in x[:200]), extensible(8, 7)))
    for ch in (2, 3, 8):
        frames = b"".join(struct.pack("<h", int(round(v * 32767 * (1 - c / ch)))) for v in x[:300] for c in range(ch))
        write("wav", f"pcm16-{ch}ch.wav", wav(1, ch, rate, 2, 16, frames))
    write("wav", "header-only.wav", wav(1, 1, rate, 2, 16, b"", data_size=2000))
    write("wav", "truncated.wav", wav(1, 1, rate, 2, 16, i16[:301]))
    write("wav", "ten-hours-claimed.wav", wav(1, 1, 16000, 2, 16, i16[:400], data_size=10 * 3600 * 16000 * 2))
    write("wav", "streamed-size.wav", wav(1, 1, rate, 2, 16, i16[:400], data_size=0xFFFFFFFF))
    odd = wav(1, 1, rate, 2, 16, i16[:200])
    write("wav", "odd-list-chunk.wav", odd[:36] + b"LIST\x03\x00\x00\x00abc\x00" + odd[36:])
    write("wav", "mp3-tag.wav", wav(0x55, 1, 44100, 1, 0, bytes(range(64))))
    write("wav", "png-renamed.wav", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x01\x00\x00\x00\x01\x08\x02\x00\x00\x00")
    write("wav", "empty.wav", b"")


def small_model():
    """The built-in model cut down to three sounds of four points each: a valid document."""
    with open(os.path.join(ROOT, "core", "lib", "assets", "builtin-model.json")) as f:
        doc = json.load(f)
    doc["name"] = "fuzz seed"
    doc["provenance"] = {"tool": "make-fuzz-corpus.py", "method": "cut from the built-in model",
                         "speakers": [], "takes": [], "notes": []}
    doc["sounds"] = [dict(s, points=s["points"][:4]) for s in doc["sounds"][:3]]
    return doc


def model_seeds():
    doc = small_model()
    text = json.dumps(doc, indent=1)
    write("model_json", "small-model.json", text)
    write("model_json", "truncated.json", text[: len(text) // 2])
    write("model_json", "nan.json", text.replace(str(doc["sounds"][0]["points"][0][0]), "NaN", 1))
    v99 = dict(doc, version=99)
    write("model_json", "version-99.json", json.dumps(v99))
    line = dict(doc, sounds=[dict(s, points=[[1.0 + 0.1 * i + 0.3 * k, 1.0 + 0.05 * i + 0.15 * k] for i in range(3)])
                             for k, s in enumerate(doc["sounds"])])
    write("model_json", "collinear.json", json.dumps(line))
    one = dict(doc, sounds=[dict(doc["sounds"][0], points=[[1.5, 1.2]])])
    write("model_json", "one-point.json", json.dumps(one))
    dup = dict(doc, sounds=[dict(s, points=[[1.5, 1.2], [1.5, 1.2]]) for s in doc["sounds"]])
    write("model_json", "duplicates.json", json.dumps(dup))
    write("model_json", "not-a-model.json", '{"format": "something-else", "version": 1}')


def param_seeds():
    # model_points: sound count, then per sound: re-id flag, point count, lattice flag, points...
    write("model_points", "three-sounds.bin", bytes([3, 0, 4, 1, 1, 2, 3, 4, 5, 6, 7, 0, 0, 4, 1, 7, 6, 5, 4, 3, 2, 1, 0,
                                                     0, 4, 0] + list(range(40, 72))))
    write("model_points", "wild.bin", bytes([2, 1, 5, 5, 0, 9] + [0xE0, 0xE4, 0xF0, 0xFF] * 12 + [1] * 8))
    # timeline_render: duration, segments, pulses, settings, size, then raw values.
    write("timeline_render", "speech.bin", bytes([0, 40, 3, 0, 30, 0, 0, 0, 120, 0, 1, 0, 60, 0, 0])
          + bytes([0, 0, 2]) + bytes([100, 128, 0, 0] * 200) + bytes([0, 24, 0]) + bytes(range(0, 64)))
    write("timeline_render", "wild.bin", bytes([0xE4, 0, 5, 0xF0, 0xE4, 1, 0xE7, 0xE0, 2]) + bytes([0xFF, 0xE4] * 64))
    # analysis: rate selector, kind, settings flag, then the signal.
    pulse = b""
    for k in range(6):
        pulse += struct.pack("<HHHH", 6000 + 2500 * k, 40000, 1200, 1600)
    write("analysis", "pulse-train-16k.bin", bytes([2, 2, 0]) + pulse)
    write("analysis", "pulse-train-192k.bin", bytes([8, 2, 0]) + pulse)
    write("analysis", "pattern-8k.bin", bytes([0, 3, 0]) + bytes(int(128 + 100 * math.sin(i / 4)) for i in range(57)))
    x = voice(2000, 16000)
    write("analysis", "pcm16-voice.bin", bytes([2, 0, 0]) + b"".join(struct.pack("<h", int(v * 30000)) for v in x))
    write("analysis", "settings.bin", bytes([5, 2, 1]) + struct.pack("<HHHHHHHH", 0, 8000, 0, 30000, 0, 40000, 0, 45000)
          + pulse)
    write("analysis", "float-nan.bin", bytes([2, 1, 0]) + struct.pack("<4f", 0.0, 0.5, float("nan"), 0.1))


if __name__ == "__main__":
    wav_seeds()
    model_seeds()
    param_seeds()
    total = sum(os.path.getsize(os.path.join(dp, f)) for dp, _, fs in os.walk(OUT) for f in fs)
    print(f"corpus written to {OUT}: {total} bytes")
