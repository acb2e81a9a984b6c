"""The spectral lines a case's physics can put on its spectra, from its characteristic frequencies.

Every line is a fixed multiple of the shaft speed (physics-spec-realism table 2.3; Wardle 1988,
Yhland 1992): unbalance at 1x, ball-diameter variation at the cage frequency and its harmonics, the
varying compliance and outer-race waviness at k BPFO, inner-race waviness at k BPFI and k BPFI -+ f_s,
ball waviness at 2k f_b and 2k f_b -+ f_c. Used by the spectrum plots and by the surrogates' line sets.
"""

from __future__ import annotations

from collections.abc import Mapping

LINE_MERGE = 1e-6  # lines whose frequencies differ by less than this (relative) are one line [-]
CAGE_HARMONICS = 3  # cage lines m f_c, m = 1..3 (ball-diameter variation: "f_c and harmonics")
SHAFT_HARMONICS = 2  # shaft lines 1x, 2x
CHARACTERISTIC_COLUMNS = ("f_shaft", "f_cage", "f_bpfo", "f_bpfi", "f_ball_spin")


def characteristic_lines(freqs: Mapping[str, float], max_frequency: float) -> tuple[tuple[str, float], ...]:
    """(name, frequency [Hz]) of every line the physics puts on the axis up to ``max_frequency`` [Hz],
    sorted by frequency, for one case's characteristic frequencies ``freqs`` (keys of
    :data:`CHARACTERISTIC_COLUMNS`, Hz). The families (physics-spec-realism section 2.3; Z f_c = BPFO,
    Z (f_s - f_c) = BPFI, f_b the ball-spin frequency):

    * ``1x``, ``2x``: m f_s (unbalance, m <= :data:`SHAFT_HARMONICS`);
    * ``cage<m>``: m f_c (ball-diameter variation, m <= :data:`CAGE_HARMONICS`);
    * ``bpfo<k>``: k BPFO (varying compliance, outer-race waviness orders kZ, kZ +- 1);
    * ``bpfi<k>``, ``bpfi<k>-1x``, ``bpfi<k>+1x``: k BPFI and k BPFI -+ f_s (inner-race orders kZ, kZ -+ 1);
    * ``ball<2k>``, ``ball<2k>-fc``, ``ball<2k>+fc``: 2k f_b and 2k f_b -+ f_c (ball waviness, even orders).

    Lines at the same frequency (within :data:`LINE_MERGE`) are kept once, under the first name."""
    missing = [c for c in CHARACTERISTIC_COLUMNS if c not in freqs]
    if missing:
        raise ValueError(f"characteristic frequencies {missing} missing (need {list(CHARACTERISTIC_COLUMNS)})")
    fs, fc, fo, fi, fb = (float(freqs[c]) for c in CHARACTERISTIC_COLUMNS)
    if not (fs > 0 and fo > 0):
        raise ValueError(f"line sets need f_shaft > 0 and f_bpfo > 0 Hz, got {fs}, {fo}")
    lines: list[tuple[str, float]] = [(f"{m}x", m * fs) for m in range(1, SHAFT_HARMONICS + 1)]
    lines += [(f"cage{m}", m * fc) for m in range(1, CAGE_HARMONICS + 1)]
    lines += [(f"bpfo{k}", k * fo) for k in range(1, int(max_frequency / fo) + 2)]
    for k in range(1, int(max_frequency / fi) + 2) if fi > 0 else ():
        lines += [(f"bpfi{k}", k * fi), (f"bpfi{k}-1x", k * fi - fs), (f"bpfi{k}+1x", k * fi + fs)]
    for k in range(1, int(max_frequency / (2 * fb)) + 2) if fb > 0 else ():
        f2 = 2 * k * fb
        lines += [(f"ball{2 * k}", f2), (f"ball{2 * k}-fc", f2 - fc), (f"ball{2 * k}+fc", f2 + fc)]
    out: list[tuple[str, float]] = []
    for name, f in sorted((ln for ln in lines if 0 < ln[1] <= max_frequency), key=lambda ln: ln[1]):
        if out and abs(f - out[-1][1]) <= LINE_MERGE * f:
            continue
        out.append((name, f))
    return tuple(out)
