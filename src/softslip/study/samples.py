"""Samples of a study, generated lazily from their index.

Sample ``i`` of a study with seed ``s`` is a function of (definition, i) alone: no list of samples
is ever built, no generator state is carried from one sample to the next, so the results do not
depend on the number of workers, on the order in which samples finish, or on which samples a
resumed study still has to run.

* The sample's seed is ``SeedSequence([s, i]).generate_state(1)[0]`` (a 32-bit whole number, the
  ``seed`` column of the table).
* A random study draws key ``k`` from ``default_rng([sample_seed, crc32(k)])``: each key has its own
  stream, so adding a key to a study does not change the values drawn for the others.
* An uncertainty sample draws its 2 n + 1 factors (link lengths, link masses, object mass) in that
  order from ``default_rng(sample_seed)``; the one-at-a-time samples follow the random ones.
* A grid sample decodes ``i`` in the mixed radix of the value lists (the last key varies fastest,
  like ``itertools.product``).

Changed in this version: the old Scenario-3 code drew all samples from one generator seeded with
the study seed, one after the other; the index-based draws give other (equally distributed)
random plants for the same seed, so paper-s3's random samples differ from earlier releases.
"""

from __future__ import annotations

import zlib
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from .definition import Distribution, StudyDefinition


@dataclass(frozen=True)
class Sample:
    """One point of a study: its index, label, seed and the scenario values it sets.

    ``values`` maps a dotted scenario key (``--set`` form) to its value; list-valued keys
    (``plant.link_length_scale``) hold lists.
    """

    index: int
    label: str
    seed: int
    values: dict[str, Any]


def sample_seed(study_seed: int, index: int) -> int:
    """The seed of sample ``index`` of a study seeded ``study_seed`` (a whole number < 2**32)."""
    return int(np.random.SeedSequence([study_seed, index]).generate_state(1, np.uint32)[0])


def _draw(d: Distribution, rng: np.random.Generator) -> float:
    if d.dist == "uniform":
        return float(rng.uniform(d.lo, d.hi))
    if d.lo is None and d.hi is None:
        return float(rng.normal(d.mean, d.std))
    # scipy.special (0.3-1 s to import) only for a truncated normal: a study of uniform draws,
    # and every process that only builds jobs, never loads it
    from scipy.special import ndtr, ndtri

    u = float(rng.random())
    a = ndtr((d.lo - d.mean) / d.std) if d.lo is not None else 0.0
    b = ndtr((d.hi - d.mean) / d.std) if d.hi is not None else 1.0
    p = a + u * (b - a)
    p = min(max(p, np.nextafter(0.0, 1.0)), np.nextafter(1.0, 0.0))
    x = float(d.mean + d.std * ndtri(p))
    lo = d.lo if d.lo is not None else -np.inf
    hi = d.hi if d.hi is not None else np.inf
    return float(min(max(x, lo), hi))


def _width(n: int) -> int:
    return max(2, len(str(max(n - 1, 0))))


def sample_at(defn: StudyDefinition, index: int) -> Sample:
    """Sample ``index`` (0 <= index < len(defn)) of the study."""
    n = len(defn)
    if not 0 <= index < n:
        raise IndexError(f"sample index {index} outside [0, {n})")
    seed = sample_seed(defn.seed, index)
    if defn.kind == "grid":
        values: dict[str, Any] = {}
        rest = index
        for key in reversed(list(defn.grid)):
            options = defn.grid[key]
            rest, j = divmod(rest, len(options))
            values[key] = options[j]
        values = {k: values[k] for k in defn.grid}
        return Sample(index, f"grid-{index:0{_width(n)}d}", seed, values)
    if defn.kind == "random":
        values = {
            key: _draw(d, np.random.default_rng([seed, zlib.crc32(key.encode("utf-8"))]))
            for key, d in defn.random.items()
        }
        return Sample(index, f"random-{index:0{_width(n)}d}", seed, values)
    return _uncertainty(defn, index, seed)


def _uncertainty(defn: StudyDefinition, index: int, seed: int) -> Sample:
    n_links, r = defn.n_links, defn.range
    if index < defn.samples:
        u = np.random.default_rng(seed).uniform(1 - r, 1 + r, size=2 * n_links + 1)
        ls, ms, mo = u[:n_links].tolist(), u[n_links : 2 * n_links].tolist(), float(u[-1])
        label = f"random-{index:0{_width(defn.samples)}d}"
    else:
        k = index - defn.samples
        j, side = divmod(k, 2)
        sign, tag = (-1, "-") if side == 0 else (1, "+")
        names = [f"l{i + 1}" for i in range(n_links)] + [f"m{i + 1}" for i in range(n_links)]
        name = (names + ["m_o"])[j]
        ls, ms, mo = [1.0] * n_links, [1.0] * n_links, 1.0
        value = 1 + sign * r
        if j < n_links:
            ls[j] = value
        elif j < 2 * n_links:
            ms[j - n_links] = value
        else:
            mo = value
        label = f"{name}{tag}{int(round(r * 100))}%"
    values = {
        "plant.link_length_scale": ls,
        "plant.link_mass_scale": ms,
        "plant.object_mass_scale": mo,
    }
    return Sample(index, label, seed, values)


def iter_samples(defn: StudyDefinition, indices: Iterable[int] | None = None) -> Iterator[Sample]:
    """The samples of ``indices`` (default: all), one at a time."""
    for i in range(len(defn)) if indices is None else indices:
        yield sample_at(defn, i)
