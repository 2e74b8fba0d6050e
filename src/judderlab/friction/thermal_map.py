"""Temperature-dependent friction: a material's conditions as a map mu(v, T), and the
"after cooling" state of a facing.

A material file (:mod:`judderlab.friction.materials`) holds one friction law per named
test condition, e.g. ``60C``, ``150C``, ``250C``, ``after-cooling-250C`` (thesis §5.3).
:func:`friction_map` turns it into a :class:`FrictionMap`:

* **Temperature conditions** are the conditions that are not ``after_cooling``. Their
  temperature is the condition's ``temperature`` field, or else the number in its name
  (``60C``, ``150-C``, ``hot_250C``: the last ``<number>C`` in the name). Two conditions at
  the same temperature, or a temperature condition without one, are a ModelError.
* **Interpolation rule**: between two neighbouring conditions at T_a < T < T_b,

      mu(v, T) = (1 - w) mu_a(v) + w mu_b(v),    w = (T - T_a) / (T_b - T_a),

  i.e. linear in T at every sliding speed v, so the value *and* the slope dmu/dv are
  linear in T between the conditions' values and slopes. Two linear laws give a linear
  law (mu0 and gradient interpolated), linear/polynomial laws a polynomial (coefficients
  interpolated); any other pair is sampled on a table of ``table_points`` speeds over
  0 .. ``table_speed`` (exact at the nodes; the table law is linear between them).
* **Bounds**: outside [T_min, T_max] the map is *not* extrapolated: the nearest
  condition's law is used (held constant in T). The conditions are nominal ("about 60,
  150 and 250 °C", thesis §5.1), so within ``range_margin`` (default 10 K) of the ends this
  is silent; beyond it an :class:`ExtrapolationWarning` is issued (once per call of
  :meth:`FrictionMap.laws_at`, with the count of such temperatures) and callers get a
  per-temperature ``clamped`` flag.

After cooling (thesis §5.3, §6.11 and ch. 9: "thermal stress followed by cooling can turn a
material judder-prone"). Each ``after_cooling`` condition has a *stress temperature* X
(its ``temperature`` field, else the number in its name: ``after-cooling-250C`` -> 250).
The rule, applied to the temperature history of the facing, engagement by engagement
(:func:`facing_states`):

1. the facing becomes **thermally stressed at X** once its temperature has reached
   T >= X - ``stress_margin`` (default 10 K: a bench stage "at about 250 °C" holds the
   temperature within a few kelvin of its target); the stress level is the highest such X
   reached so far and is never lost (thermal stress changes the facing for good);
2. a stressed facing counts as **cooled** while its temperature is below
   ``cooled_below`` (default 100 °C: below the healthy operating maximum the thesis
   quotes, "mean surface 80-90 °C, never > 130 °C", thesis §3.18);
3. while stressed *and* cooled, the after-cooling law of its stress level applies;
   otherwise (not stressed, or hot again) the temperature map applies.

A material without after-cooling conditions never leaves the temperature map (the
result says so: :attr:`FrictionMap.after_cooling` is empty).

The facing temperature is the pressure-plate temperature: the dynamometer conditions are
defined by the pressure-plate temperature measured 4 mm below the friction face (§5.3).

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI, 2010 (§3.18, §5.1, §5.3, ch. 6).
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass

import numpy as np

from judderlab.errors import ModelError
from judderlab.friction.laws import LinearFriction, PolynomialFriction, TableFriction

__all__ = [
    "DEFAULT_COOLED_BELOW",
    "DEFAULT_RANGE_MARGIN",
    "DEFAULT_STRESS_MARGIN",
    "STATE_MAP",
    "ExtrapolationWarning",
    "FrictionMap",
    "blend_laws",
    "condition_temperature",
    "facing_states",
    "friction_map",
]

DEFAULT_COOLED_BELOW = 100.0  # [degC] see module docstring, rule 2
DEFAULT_STRESS_MARGIN = 10.0  # [K] see module docstring, rule 1
DEFAULT_RANGE_MARGIN = 10.0  # [K] see module docstring, bounds
STATE_MAP = -1  # facing_states(): index meaning "the temperature map applies"

_NAME_TEMPERATURE = re.compile(r"(\d+(?:\.\d+)?)\s*(?:deg)?C(?![A-Za-z])", re.IGNORECASE)


class ExtrapolationWarning(UserWarning):
    """A friction map was asked for a temperature outside its conditions' range."""


def condition_temperature(condition) -> float | None:
    """The temperature of a condition [degC]: its ``temperature`` field, else the last
    ``<number>C`` in its name (``"250C"``, ``"after-cooling-150C"``), else None."""
    if condition.temperature is not None:
        return float(condition.temperature)
    found = _NAME_TEMPERATURE.findall(condition.name)
    return float(found[-1]) if found else None


def _coefficients(law):
    if isinstance(law, LinearFriction):
        return np.array([law.mu0, law.gradient], dtype=float)
    return np.asarray(law.coefficients, dtype=float)


def blend_laws(law_a, law_b, weight: float, *, table_speed: float = 12.0, table_points: int = 49):
    """The law (1 - weight) mu_a(v) + weight mu_b(v), 0 <= weight <= 1.

    Parameters
    ----------
    law_a, law_b : FrictionLaw
    weight : float
        interpolation weight of ``law_b``. [-]
    table_speed : float
        upper end of the sampled table when the laws are neither linear nor polynomial
        (12 m/s: above the fastest sliding on the bench, 7.1 m/s at 800 rpm plus the
        disc's swing of about 1 m/s). [m/s]
    table_points : int
        nodes of that table.

    Returns
    -------
    FrictionLaw
        LinearFriction for two linear laws, PolynomialFriction for linear/polynomial
        pairs (exact), two dynamic laws of one kind with their parameters interpolated,
        else a TableFriction sampled at ``table_points`` speeds.
    """
    w = float(weight)
    if w == 0.0:
        return law_a
    if w == 1.0:
        return law_b
    if isinstance(law_a, LinearFriction) and isinstance(law_b, LinearFriction):
        return LinearFriction((1 - w) * law_a.mu0 + w * law_b.mu0, (1 - w) * law_a.gradient + w * law_b.gradient)
    polys = (LinearFriction, PolynomialFriction)
    if isinstance(law_a, polys) and isinstance(law_b, polys):
        a, b = _coefficients(law_a), _coefficients(law_b)
        n = max(a.size, b.size)
        a, b = np.pad(a, (0, n - a.size)), np.pad(b, (0, n - b.size))
        return PolynomialFriction(tuple(float(c) for c in (1 - w) * a + w * b))
    from judderlab.friction.registry import spec_of

    spec = spec_of(law_a, exact=True)
    if spec is not None and spec.dynamic and type(law_b) is type(law_a):
        # two dynamic laws of one kind (LuGre, Dahl): their parameters interpolated (a table
        # cannot carry a state); the steady-state curve of LuGre blends exactly in its
        # levels and viscous term, and to first order in the Stribeck velocity
        a, b = spec.values(law_a), spec.values(law_b)
        return spec.cls(**{k: (1 - w) * a[k] + w * b[k] for k in a})
    v = np.linspace(0.0, table_speed, table_points)
    mu = (1 - w) * np.asarray(law_a.mu(v), dtype=float) + w * np.asarray(law_b.mu(v), dtype=float)
    return TableFriction(tuple(float(x) for x in v), tuple(float(m) for m in mu))


@dataclass(frozen=True)
class FrictionMap:
    """mu(v, T) of a material, with its after-cooling laws.

    Attributes
    ----------
    material : str
    temperatures : tuple of float
        the temperature conditions' temperatures, increasing. [degC]
    names : tuple of str
        their condition names.
    laws : tuple of FrictionLaw
        their laws.
    after_cooling : tuple of (float, str, FrictionLaw)
        (stress temperature [degC], condition name, law), increasing in temperature.
    cooled_below : float
        a stressed facing below this temperature counts as cooled. [degC]
    stress_margin : float
        a facing counts as stressed at X once T >= X - stress_margin. [K]
    range_margin : float
        temperatures within this of the range's ends take the end condition silently;
        beyond it they are flagged as clamped (and warned about). [K]
    """

    material: str
    temperatures: tuple
    names: tuple
    laws: tuple
    after_cooling: tuple = ()
    cooled_below: float = DEFAULT_COOLED_BELOW
    stress_margin: float = DEFAULT_STRESS_MARGIN
    range_margin: float = DEFAULT_RANGE_MARGIN

    @property
    def range(self) -> tuple[float, float]:
        """(T_min, T_max) of the temperature conditions. [degC]"""
        return self.temperatures[0], self.temperatures[-1]

    def law_at(self, temperature: float):
        """The law at one temperature [degC] and whether it was clamped to the range.

        Returns
        -------
        law : FrictionLaw
        label : str
            the condition name, or "A..B" between conditions A and B.
        clamped : bool
            the temperature was outside the range by more than ``range_margin`` (the
            nearest condition was used).
        """
        T = float(temperature)
        if not math.isfinite(T):
            raise ModelError(f"temperature must be finite, got {temperature!r}", field=f"{self.material}.temperature")
        ts = self.temperatures
        if T <= ts[0]:
            return self.laws[0], self.names[0], T < ts[0] - self.range_margin
        if T >= ts[-1]:
            return self.laws[-1], self.names[-1], T > ts[-1] + self.range_margin
        k = int(np.searchsorted(ts, T, side="right")) - 1
        w = (T - ts[k]) / (ts[k + 1] - ts[k])
        if w == 0.0:
            return self.laws[k], self.names[k], False
        return blend_laws(self.laws[k], self.laws[k + 1], w), f"{self.names[k]}..{self.names[k + 1]}", False

    def mu(self, v, temperature):
        """mu(v, T) [-] for sliding speeds v [m/s] at one temperature T [degC] (clamped, warns)."""
        law, _, clamped = self.law_at(temperature)
        if clamped:
            self._warn(1)
        return np.asarray(law.mu(np.asarray(v, dtype=float)), dtype=float)

    def laws_at(self, temperatures, stress=None):
        """Laws for many temperatures (and facing states).

        Parameters
        ----------
        temperatures : array_like
            facing temperatures. [degC]
        stress : array_like of int, optional
            per temperature, the index into :attr:`after_cooling` whose law applies, or
            :data:`STATE_MAP` (see :func:`facing_states`); default: the map everywhere.

        Returns
        -------
        laws : list of FrictionLaw
        labels : list of str
            condition names ("60C", "60C..150C", "after-cooling-250C").
        clamped : ndarray of bool
            the map was asked outside its range (nearest condition used). One
            ExtrapolationWarning is issued when any is.
        """
        T = np.asarray(temperatures, dtype=float).ravel()
        st = np.full(T.size, STATE_MAP) if stress is None else np.asarray(stress, dtype=int).ravel()
        laws, labels = [], []
        clamped = np.zeros(T.size, dtype=bool)
        cache: dict = {}
        for j, (t, s) in enumerate(zip(T.tolist(), st.tolist())):
            if s != STATE_MAP:
                _, name, law = self.after_cooling[s]
                laws.append(law)
                labels.append(name)
                continue
            got = cache.get(t)
            if got is None:
                got = cache[t] = self.law_at(t)
            laws.append(got[0])
            labels.append(got[1])
            clamped[j] = got[2]
        if clamped.any():
            self._warn(int(clamped.sum()))
        return laws, labels, clamped

    def _warn(self, count):
        lo, hi = self.range
        warnings.warn(f"{self.material}: {count} temperature(s) more than {self.range_margin:g} K outside the "
                      f"conditions' range {lo:g} .. {hi:g} degC; the nearest condition's law was used "
                      f"(no extrapolation)",
                      ExtrapolationWarning, stacklevel=3)

    @property
    def stress_temperatures(self) -> np.ndarray:
        """Stress temperatures X of the after-cooling conditions, increasing. [degC]"""
        return np.array([x for x, _, _ in self.after_cooling], dtype=float)


def friction_map(material, *, cooled_below: float | None = None, stress_margin: float | None = None,
                 range_margin: float | None = None) -> FrictionMap:
    """Build the friction map mu(v, T) of a :class:`~judderlab.friction.materials.Material`.

    Parameters
    ----------
    material : Material
    cooled_below : float, optional
        see the module docstring, rule 2. [degC] Default 100 degC.
    stress_margin : float, optional
        see rule 1. [K] Default 10 K.
    range_margin : float, optional
        see the bounds. [K] Default 10 K.

    Raises
    ------
    ModelError
        no temperature condition, a condition whose temperature is unknown, two at the
        same temperature, or two after-cooling conditions with the same stress temperature.
    """
    cooled_below = DEFAULT_COOLED_BELOW if cooled_below is None else float(cooled_below)
    stress_margin = DEFAULT_STRESS_MARGIN if stress_margin is None else float(stress_margin)
    range_margin = DEFAULT_RANGE_MARGIN if range_margin is None else float(range_margin)
    if not (math.isfinite(cooled_below) and math.isfinite(stress_margin) and stress_margin >= 0
            and math.isfinite(range_margin) and range_margin >= 0):
        raise ModelError(f"expected a finite cooled_below and margins >= 0, got {cooled_below!r}, "
                         f"{stress_margin!r}, {range_margin!r}", field="facing")
    regular, cooled = [], []
    for cond in material.conditions:
        T = condition_temperature(cond)
        if T is None:
            raise ModelError(f"condition {cond.name!r} has no temperature: give 'temperature' in the file or a "
                             f"name such as '150C'", file=material.file, field=f"conditions.{cond.name}")
        (cooled if cond.after_cooling else regular).append((T, cond.name, cond.law))
    if not regular:
        raise ModelError("a friction map needs at least one temperature condition (not after cooling)",
                         file=material.file, field="conditions")
    for group, what in ((regular, "temperature"), (cooled, "after-cooling")):
        group.sort(key=lambda item: item[0])
        for (ta, na, _), (tb, nb, _) in zip(group, group[1:]):
            if ta == tb:
                raise ModelError(f"two {what} conditions at {ta:g} degC: {na!r} and {nb!r}",
                                 file=material.file, field=f"conditions.{nb}")
    return FrictionMap(material=material.name, temperatures=tuple(t for t, _, _ in regular),
                       names=tuple(n for _, n, _ in regular), laws=tuple(law for _, _, law in regular),
                       after_cooling=tuple(cooled), cooled_below=cooled_below, stress_margin=stress_margin,
                       range_margin=range_margin)


def facing_states(temperatures, stress_temperatures, *, cooled_below: float = DEFAULT_COOLED_BELOW,
                  stress_margin: float = DEFAULT_STRESS_MARGIN, initial: int = STATE_MAP, peaks=None):
    """The after-cooling state of a facing along its temperature history.

    Parameters
    ----------
    temperatures : array_like
        facing temperature at each engagement, in time order. [degC]
    stress_temperatures : array_like
        the after-cooling conditions' stress temperatures X, increasing. [degC]
    cooled_below : float
        rule 2 of the module docstring. [degC]
    stress_margin : float
        rule 1. [K]
    initial : int
        stress level before the first engagement (index into ``stress_temperatures``, or
        STATE_MAP for a fresh facing), to continue a history.
    peaks : array_like, optional
        the highest temperature reached up to each engagement, if it exceeds the
        engagements' start temperatures (e.g. the rise of earlier engagements before they
        cooled). [degC] Default: the running maximum of ``temperatures``.

    Returns
    -------
    applies : ndarray of int
        per engagement, the index of the after-cooling law that applies (stressed and
        cooled), or STATE_MAP (-1) when the temperature map applies.
    level : ndarray of int
        per engagement, the stress level reached so far (STATE_MAP if none).

    Notes
    -----
    The stress level is updated with the engagement's own temperature first, so an
    engagement at 250 degC is itself "stressed at 250" (and hot, so the map applies).
    """
    T = np.asarray(temperatures, dtype=float).ravel()
    X = np.asarray(stress_temperatures, dtype=float).ravel()
    applies = np.full(T.size, STATE_MAP, dtype=int)
    level = np.full(T.size, STATE_MAP, dtype=int)
    if X.size == 0:
        return applies, level
    # highest level whose threshold the running maximum temperature has reached
    running = np.maximum.accumulate(T if peaks is None else np.maximum(np.asarray(peaks, dtype=float).ravel(), T)) \
        if T.size else T
    reached = np.searchsorted(X - stress_margin, running, side="right") - 1
    level[:] = np.maximum(reached, int(initial))
    cool = (T < cooled_below) & (level != STATE_MAP)
    applies[cool] = level[cool]
    return applies, level
