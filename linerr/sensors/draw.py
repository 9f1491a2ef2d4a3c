"""Draws: the values the sensor terms take in one run.

A :class:`Draw` maps every *enabled* source of a set to the value it takes in a run (SI). Constant
terms get ``sign * tolerance`` (deterministic, the thesis's analysis) or a zero-mean normal sample
with the tolerance as one sigma (random, Monte Carlo). Noise densities, Gauss-Markov one sigmas
(the process itself is drawn by the corruption, from its ``rng``), pulse weights, lag time
constants and limits are nominal parameters and keep their (scaled) tolerance in both modes.
A source absent from the draw is switched off.

A quantizer also has a state: the remainder it starts from, as a fraction of a pulse (its
*phase*). A real pulse counter starts at an unknown point of its first pulse, so a random draw
takes each quantization source's phase uniform on ``[0, 1)``; a deterministic draw starts it at
``1/2`` (:data:`CENTRED_PHASE`), which makes the remainder-carrying floor quantizer a rounding of
the accumulated signal: the error of the accumulated output lies in ``[-w/2, w/2)``, with no
``-w/2`` mean offset (a start at 0 gives the error range ``(-w, 0]``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from linerr.errors import LinerrError
from linerr.sensors.spec import SensorSet, match_sources, matches

__all__ = ["CENTRED_PHASE", "DRAW_MODES", "Draw", "make_draw"]

DRAW_MODES: tuple[str, ...] = ("deterministic", "random", "explicit")

CENTRED_PHASE = 0.5
"""Initial quantizer remainder (fraction of a pulse) of a source without a drawn phase."""


@dataclass(frozen=True)
class Draw:
    """Values of the enabled sources of one run.

    Parameters
    ----------
    set_name : str
        Name of the :class:`~linerr.sensors.SensorSet` the draw was made for.
    values : mapping of str to float
        Enabled source name -> value in SI: the drawn coefficient of a ``constant`` source, the
        density of a ``white_noise`` source, the pulse weight of a ``quantization`` source, the
        time constant of a ``lag`` and the limit of a ``limit``. Sources not listed are off.
    mode : str, optional
        ``"deterministic"``, ``"random"`` or ``"explicit"`` (values given by hand).
    phases : mapping of str to float, optional
        Quantization source -> initial remainder, a fraction of a pulse in ``[0, 1)``; a
        quantization source not listed starts at :data:`CENTRED_PHASE`.
    """

    set_name: str
    values: Mapping[str, float]
    mode: str = "explicit"
    phases: Mapping[str, float] = field(default_factory=dict)
    enabled: frozenset[str] = field(init=False)

    def __post_init__(self) -> None:
        if self.mode not in DRAW_MODES:
            raise LinerrError(f"draw.mode: {self.mode!r}, allowed {', '.join(DRAW_MODES)}")
        clean: dict[str, float] = {}
        for name, value in dict(self.values).items():
            v = float(value)
            if not math.isfinite(v):
                raise LinerrError(f"draw.values.{name}: must be finite, got {value!r}")
            clean[name] = v
        phases: dict[str, float] = {}
        for name, value in dict(self.phases).items():
            p = float(value)
            if not (math.isfinite(p) and 0.0 <= p < 1.0):
                raise LinerrError(
                    f"draw.phases.{name}: {value!r} is not allowed; an initial quantizer remainder "
                    "is a fraction of a pulse in [0, 1)"
                )
            phases[name] = p
        object.__setattr__(self, "values", MappingProxyType(clean))
        object.__setattr__(self, "phases", MappingProxyType(phases))
        object.__setattr__(self, "enabled", frozenset(clean))

    def phase(self, name: str) -> float:
        """Initial quantizer remainder of a quantization source (fraction of a pulse)."""
        return self.phases.get(name, CENTRED_PHASE)

    def value(self, name: str) -> float:
        """The drawn value of one source.

        Parameters
        ----------
        name : str
            Source name (``"gyro.bias.x"``).

        Returns
        -------
        float
            SI value; 0.0 when the source is off in this draw.
        """
        return self.values.get(name, 0.0)

    @classmethod
    def ideal(cls, sensor_set: SensorSet | str) -> Draw:
        """A draw with every source off (ideal sensors)."""
        name = sensor_set if isinstance(sensor_set, str) else sensor_set.name
        return cls(set_name=name, values={}, mode="explicit")


def _scale_for(name: str, scale: Mapping[str, float] | None) -> float:
    """Most specific (longest) matching scale prefix wins; 1.0 when none matches."""
    if not scale:
        return 1.0
    best: tuple[int, float] | None = None
    for pattern, factor in scale.items():
        if matches(name, pattern) and (best is None or len(pattern) > best[0]):
            best = (len(pattern), float(factor))
    return 1.0 if best is None else best[1]


def _phase_stream(gen: np.random.Generator) -> np.random.Generator:
    """An independent child stream for the quantizer phases (``Generator.spawn``: it takes no
    numbers from `gen`, so the noise drawn after the draw is the same with quantization on or
    off); a generator without a seed sequence gives its own numbers."""
    try:
        return gen.spawn(1)[0]
    except (AttributeError, TypeError, ValueError):
        return gen


def make_draw(
    sensor_set: SensorSet,
    *,
    mode: str = "deterministic",
    rng: np.random.Generator | int | None = None,
    only: str | Iterable[str] | None = None,
    exclude: str | Iterable[str] | None = None,
    scale: Mapping[str, float] | None = None,
) -> Draw:
    """Draw the values of a set's sources for one run.

    Parameters
    ----------
    sensor_set : SensorSet
    mode : {"deterministic", "random"}
        Deterministic: each constant term at ``sign * tolerance``. Random: each constant term an
        independent N(0, tolerance^2) sample (signs ignored). Other kinds keep their nominal value.
    rng : numpy.random.Generator or int, optional
        Required for ``mode="random"``. One standard normal is drawn for *every* constant source
        of the set in set order, whether it is enabled or not, so switching terms on and off
        with `only` / `exclude` does not change the values of the others (common random numbers);
        then, when the set has quantization sources, one uniform phase on ``[0, 1)`` for every
        one of them, likewise, from a child stream (``rng.spawn``), so the numbers the noise
        takes from `rng` afterwards do not depend on the quantizers.
    only : str or iterable of str, optional
        Names, groups or wildcard patterns of the sources to switch on; default all.
    exclude : str or iterable of str, optional
        Sources to switch off (applied after `only`).
    scale : mapping of str to float, optional
        Pattern -> factor on the tolerance (``{"gyro.bias": 0.5}`` halves the gyro biases); the
        longest matching pattern wins. Factors must be >= 0.

    Returns
    -------
    Draw

    Raises
    ------
    LinerrError
        Unknown mode, a pattern that matches nothing, a negative factor, random mode without rng.
    """
    if mode not in ("deterministic", "random"):
        raise LinerrError(f'draw.mode: "{mode}", allowed deterministic, random')
    on = set(sensor_set.names if only is None else match_sources(sensor_set, only, where="only"))
    if exclude is not None:
        on -= set(match_sources(sensor_set, exclude, where="exclude"))
    if scale:
        for pattern, factor in scale.items():
            match_sources(sensor_set, pattern, where="scale")
            if not (isinstance(factor, int | float) and math.isfinite(factor) and factor >= 0):
                raise LinerrError(f"scale.{pattern}: factor must be a number >= 0, got {factor!r}")
    constants = [s for s in sensor_set.sources if s.kind == "constant"]
    normals: np.ndarray | None = None
    phases: dict[str, float] = {}
    if mode == "random":
        if rng is None:
            raise LinerrError(
                "make_draw: random draws need an explicit rng (numpy.random.Generator or seed)"
            )
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        normals = gen.standard_normal(len(constants))
        quants = [s.name for s in sensor_set.sources if s.kind == "quantization"]
        if quants:
            drawn = _phase_stream(gen).uniform(0.0, 1.0, len(quants))
            phases = {n: float(p) for n, p in zip(quants, drawn, strict=True) if n in on}
    index = {s.name: i for i, s in enumerate(constants)}
    values: dict[str, float] = {}
    for src in sensor_set.sources:
        if src.name not in on:
            continue
        level = src.tolerance * _scale_for(src.name, scale)
        if src.kind == "constant":
            if normals is not None:
                values[src.name] = level * float(normals[index[src.name]])
            else:
                values[src.name] = src.sign * level
        else:
            if src.kind == "limit" and level <= 0.0:
                raise LinerrError(f"scale: {src.name} would become a zero limit")
            values[src.name] = level
    return Draw(set_name=sensor_set.name, values=values, mode=mode, phases=phases)
