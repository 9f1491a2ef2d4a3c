"""The thesis's qualitative claims (Reynolds 1979, as digested in the seed README) against
linerr's numbers for the same cases.

The numbers are those of the linear model (proved against the simulator by the cases of this
package) on the scenario's trajectory at 30 min and at 84 min. Verdicts are computed from the
numbers with a by-eye reading tolerance: a magnitude read from a figure "agrees" within a factor
1.5, is "of the same order" within a factor 3, and "differs" beyond. Where linerr differs, the
sentence says why; the common reasons are that the thesis's figures were read by eye from a
different simulation (Draper Lab's F-4 6-DOF simulation with structural modes, whose profile
timings, roll rates and climb rates are not given and were reconstructed for linerr), and that its
sign conventions for the sensor terms are not stated.

Each claim is a small function of a :class:`ClaimContext` returning its
:class:`ThesisClaim` (none when the scenario lacks the terms it needs); :data:`CLAIMS` lists them
in report order and :func:`thesis_claims` runs the table.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["CLAIMS", "THESIS_DIFFERENCE_NOTE", "ClaimContext", "ThesisClaim", "thesis_claims"]

FloatArray = NDArray[np.float64]

FT = 0.3048  # m
NMI = 1852.0  # m
DEG = np.pi / 180.0  # rad
HOUR = 3600.0  # s

THESIS_DIFFERENCE_NOTE = (
    "The thesis's numbers were read by eye from figures (lost in the OCR) of a different "
    "simulation: Draper Lab's F-4 6-DOF model with structural modes, along a profile whose "
    "timings, roll rates and climb rates are not given (linerr's bundled profile reconstructs them "
    "plausibly, docs/profile.md), and with sign conventions for its sensor terms that the text "
    "does not state. Agreement is therefore expected in kind and order of magnitude, not digit "
    "for digit."
)


@dataclass(frozen=True)
class ThesisClaim:
    """One claim and linerr's numbers for it.

    Attributes
    ----------
    id : str
    claim : str
        What the thesis reported.
    case : str
        What linerr computed.
    numbers : dict of str to float
        linerr's figures (units in the key names).
    verdict : str
        ``"agrees"``, ``"partly"``, ``"same order"``, ``"differs"`` or ``"not compared"``.
    sentence : str
        One sentence on the agreement or the difference, from the numbers.
    """

    id: str
    claim: str
    case: str
    numbers: dict[str, float]
    verdict: str
    sentence: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "id": self.id,
            "claim": self.claim,
            "case": self.case,
            "numbers": {k: float(v) for k, v in self.numbers.items()},
            "verdict": self.verdict,
            "sentence": self.sentence,
        }


def _factor_verdict(value: float, ref: float) -> str:
    if ref == 0.0 or not np.isfinite(value) or value * ref <= 0.0:
        return "differs"
    r = abs(value / ref)
    if 1 / 1.5 <= r <= 1.5:
        return "agrees"
    if 1 / 3 <= r <= 3:
        return "same order"
    return "differs"


def _slope(t: FloatArray, y: FloatArray, t0: float, t1: float) -> float:
    m = (t >= t0) & (t <= t1)
    return float(np.polyfit(t[m], y[m], 1)[0])


def _rms(y: FloatArray) -> float:
    return float(np.sqrt(np.mean(np.asarray(y) ** 2)))


def _has(budget: Any, prefix: str) -> bool:
    return any(n.startswith(prefix + ".") for n in budget.responses.names)


@dataclass
class ClaimContext:
    """What the claims are computed from (one per :func:`thesis_claims` call).

    Attributes
    ----------
    budget_30 : ErrorBudget
        The scenario's budget on the 30-min trajectory.
    budget_84 : ErrorBudget or None
        The budget on the 84-min trajectory.
    segments : list
        The 30-min trajectory's segment spans (``label``, ``kind``, ``t_start``, ``t_end``).
    v_lim, p_rate, p_floor : float
        Velocity limit (m/s), horizontal-position rate (m/s) and floor (m) of the spec.
    structure : sequence of StructuralCase or None
        The validation's structural-mode cases (:func:`linerr.validate.run_structural_cases`),
        None when they were not run.
    """

    budget_30: Any
    budget_84: Any | None
    segments: list[Any]
    v_lim: float
    p_rate: float
    p_floor: float
    structure: Sequence[Any] | None = None
    _cases: dict[tuple[int, str], dict[str, FloatArray]] = field(default_factory=dict, repr=False)

    @property
    def time(self) -> FloatArray:
        """Output instants of the 30-min budget, s."""
        return np.asarray(self.budget_30.time)

    def case(self, name: str, bud: Any = None) -> dict[str, FloatArray]:
        """A named combination (:meth:`ErrorBudget.case`) of the 30-min (or the given) budget,
        computed once."""
        bud = self.budget_30 if bud is None else bud
        key = (id(bud), name)
        if key not in self._cases:
            self._cases[key] = {k: np.asarray(v) for k, v in bud.case(name).items()}
        return self._cases[key]

    def meets(self, c: dict[str, FloatArray], tt: FloatArray) -> tuple[float, float, float]:
        """Peak horizontal velocity error (m/s), its ratio to the limit, and the largest ratio
        of the horizontal position error to its limit."""
        vmax = max(float(np.max(np.abs(c["v_north"]))), float(np.max(np.abs(c["v_east"]))))
        lim = np.maximum(self.p_rate * tt, self.p_floor)
        pr = float(np.max(c["horizontal_position"] / lim))
        return vmax, vmax / self.v_lim, pr

    def worst_time(self, c: dict[str, FloatArray], tt: FloatArray) -> float:
        """Time (s) of the largest horizontal position error relative to its limit."""
        lim = np.maximum(self.p_rate * tt, self.p_floor)
        return float(tt[int(np.argmax(c["horizontal_position"] / lim))])


def _gyro_bias_ramps(ctx: ClaimContext) -> list[ThesisClaim]:
    """Gyro bias alone: the yaw ramp and the east-velocity ramp."""
    b = ctx.budget_30
    t = ctx.time
    case = ctx.case
    out: list[ThesisClaim] = []
    # 1. gyro bias: Euler angles ramp at the bias rate; yaw keeps ramping
    if _has(b, "gyro.bias"):
        c = case("gyro.bias")
        s0 = _slope(t, c["yaw"], 0.0, min(200.0, t[-1])) / DEG * HOUR
        s1 = _slope(t, c["yaw"], t[-1] - 150.0, t[-1]) / DEG * HOUR
        v = _factor_verdict(abs(s0), 0.01)
        keeps = abs(s1) >= 0.5 * abs(s0) and s1 * s0 > 0
        verdict = v if keeps else ("partly" if v == "agrees" else v)
        out.append(
            ThesisClaim(
                "gyro_bias_yaw_ramp",
                "Gyro bias alone: Euler angles ramp at the bias rate (0.01 deg/hr); yaw keeps "
                "ramping.",
                "gyro.bias (all three axes), yaw slope over the first 200 s and the last 150 s",
                {"yaw_slope_first_200s_deg_per_hr": s0, "yaw_slope_last_150s_deg_per_hr": s1},
                verdict,
                f"Yaw ramps at {s0:+.4f} deg/hr at first, the bias rate; "
                + (
                    f"it still ramps at {s1:+.4f} deg/hr at the end."
                    if keeps
                    else f"later it slows to {s1:+.4f} deg/hr because the north-gyro bias's east "
                    "position drift adds eps t tan(lat) to the yaw error, an effect a by-eye "
                    "reading of a 30-min plot would not separate."
                ),
            )
        )
        # 2. east velocity ramps about 3.5 ft/s per hour
        sv = _slope(t, c["v_east"], 0.0, t[-1]) / FT * HOUR
        vf = float(c["v_east"][-1]) / FT
        ver = _factor_verdict(abs(sv), 3.5)
        out.append(
            ThesisClaim(
                "gyro_bias_v_east_ramp",
                "Gyro bias alone: east velocity error ramps about 3.5 ft/s per hour.",
                "gyro.bias, least-squares slope of v_east over the profile",
                {"v_east_slope_ft_s_per_hr": sv, "v_east_final_ft_s": vf},
                ver,
                f"linerr's east velocity error ramps at {abs(sv):.2f} ft/s per hour "
                f"({vf:+.3f} ft/s at {t[-1] / 60:.0f} min), "
                + (
                    "as the thesis read."
                    if ver == "agrees"
                    else "a different rate from the thesis's figure, read by eye from a different "
                    "simulation and profile."
                ),
            )
        )
    return out


def _gyro_group_dominance(ctx: ClaimContext) -> list[ThesisClaim]:
    """Which gyro term group dominates north velocity, yaw, roll and east velocity."""
    b = ctx.budget_30
    t = ctx.time
    case = ctx.case
    segs = ctx.segments
    out: list[ThesisClaim] = []
    # 3. bias dominates north velocity; 4. misalignment dominates yaw, roll, v_east
    groups = [g for g in ("gyro.bias", "gyro.misalignment", "gyro.scale_factor") if _has(b, g)]
    if len(groups) >= 2:
        rms = {
            g: {o: _rms(case(g)[o]) for o in ("roll", "yaw", "v_north", "v_east")} for g in groups
        }
        top: dict[str, str] = {}
        for o in ("roll", "yaw", "v_north", "v_east"):
            top[o] = max(groups, key=lambda g: rms[g][o])
        ok = top["v_north"] == "gyro.bias"
        out.append(
            ThesisClaim(
                "gyro_bias_dominates_v_north",
                "Gyro bias dominates the north velocity error.",
                "RMS of v_north over the profile per gyro term group",
                {f"v_north_rms_ft_s[{g}]": rms[g]["v_north"] / FT for g in groups},
                "agrees" if ok else "differs",
                f"The largest gyro contribution to v_north is {top['v_north']} "
                f"({rms[top['v_north']]['v_north'] / FT:.3f} ft/s RMS)"
                + ("." if ok else "; the thesis's by-eye ranking is not reproduced."),
            )
        )
        if "gyro.misalignment" in groups:
            wins = [o for o in ("yaw", "roll", "v_east") if top[o] == "gyro.misalignment"]
            c = case("gyro.misalignment")
            k = int(np.argmax(np.abs(c["yaw"])))
            seg = next(
                (s.label for s in segs if s.t_start <= t[k] <= s.t_end + 1e-9), "unknown segment"
            )
            verdict = "agrees" if len(wins) == 3 else ("partly" if wins else "differs")
            out.append(
                ThesisClaim(
                    "gyro_misalignment_dominant",
                    "Gyro misalignment: dominant in yaw and roll errors and in east velocity, "
                    "steps at snap rolls, largest during the loiter.",
                    "RMS per gyro term group; time of the peak |yaw| of gyro.misalignment",
                    {
                        **{
                            f"{o}_rms[gyro.misalignment]": rms["gyro.misalignment"][o]
                            for o in ("yaw", "roll", "v_east")
                        },
                        "yaw_peak_time_s": float(t[k]),
                    },
                    verdict,
                    f"Misalignment is the largest gyro term in {', '.join(wins) or 'none'} of "
                    f"yaw, roll and v_east; its yaw error peaks at {t[k]:.0f} s ({seg})"
                    + (
                        "."
                        if len(wins) == 3
                        else "; where another term leads, the ranking depends on the "
                        "reconstructed manoeuvre rates and on the unstated signs of the terms."
                    ),
                )
            )
    return out


def _gyro_scale_factor_steps(ctx: ClaimContext) -> list[ThesisClaim]:
    """Gyro scale factor: the roll steps at the snap rolls."""
    b = ctx.budget_30
    t = ctx.time
    case = ctx.case
    segs = ctx.segments
    out: list[ThesisClaim] = []
    # 5. scale factor roll steps at snap rolls
    rolls = [s for s in segs if s.kind == "snap_roll" and s.t_end + 2.0 <= t[-1]]
    if _has(b, "gyro.scale_factor") and rolls:
        c = case("gyro.scale_factor")
        steps = []
        for s in rolls:
            i0 = int(np.searchsorted(t, s.t_start - 1.0))
            i1 = int(np.searchsorted(t, s.t_end + 1.0))
            steps.append(float(c["roll"][i1] - c["roll"][i0]) / DEG)
        mags = [abs(x) for x in steps]
        signs_ok = len(steps) >= 2 and steps[1] * steps[0] < 0
        mag_ok = all(_factor_verdict(m, 0.0019) == "agrees" for m in mags)
        out.append(
            ThesisClaim(
                "gyro_scale_factor_roll_steps",
                "Gyro scale factor: roll-angle steps of about 0.0019 deg at each snap roll, "
                "negative for the roll in the opposite direction.",
                "gyro.scale_factor, roll error change across each snap roll",
                {f"roll_step_deg[{s.label}]": x for s, x in zip(rolls, steps, strict=True)},
                "agrees"
                if (mag_ok and signs_ok)
                else ("partly" if mag_ok or signs_ok else "differs"),
                "The roll error steps by "
                + ", ".join(f"{x:+.5f}" for x in steps)
                + " deg (5 ppm x 360 deg = 0.0018 deg), the second roll, flown the other way, "
                "with the opposite sign; the thesis's 0.0019 deg was read from a plot.",
            )
        )
    return out


def _gyro_random_walk(ctx: ClaimContext) -> list[ThesisClaim]:
    """Gyro random walk: negligible?"""
    b = ctx.budget_30
    out: list[ThesisClaim] = []
    # 6. random walk negligible
    if _has(b, "gyro.random_walk") or any(
        n.startswith("gyro.random_walk.") for n in b.covariance.names
    ):
        sig_rw = b.covariance.sigma("gyro.random_walk")
        sig_g = b.covariance.sigma("gyro")
        r_h = float(sig_rw["horizontal_position"][-1] / sig_g["horizontal_position"][-1])
        r_v = float(np.max(sig_rw["v_east"]) / np.max(sig_g["v_east"]))
        out.append(
            ThesisClaim(
                "gyro_random_walk_negligible",
                "Gyro random walk: negligible.",
                "one-sigma of gyro.random_walk over that of every gyro term, 30 min",
                {"horizontal_position_ratio": r_h, "v_east_peak_ratio": r_v},
                "agrees" if max(r_h, r_v) < 0.05 else "differs",
                f"Random walk gives {100 * r_h:.2f} % of the gyro terms' horizontal one-sigma "
                f"and {100 * r_v:.2f} % of their east-velocity one-sigma"
                + (
                    ": negligible."
                    if max(r_h, r_v) < 0.05
                    else ": not negligible statistically. At 0.005 deg/sqrt(hr) (an OCR repair "
                    "of the printed deg/hr) the angle one-sigma after 30 min, 0.0035 deg, is "
                    "comparable to the 0.005 deg a 0.01 deg/hr bias builds; the thesis judged "
                    "one noise realization by eye against deterministic runs."
                ),
            )
        )
    return out


def _all_gyro_84min(ctx: ClaimContext) -> list[ThesisClaim]:
    """All gyro errors at 84 min."""
    case = ctx.case
    v_lim = ctx.v_lim
    p_rate = ctx.p_rate
    p_floor = ctx.p_floor
    budget_84 = ctx.budget_84
    out: list[ThesisClaim] = []
    # 7. all gyro errors at 84 min
    if budget_84 is not None:
        t8 = np.asarray(budget_84.time)
        c = case("gyro", budget_84)
        k = int(np.argmax(np.abs(c["v_north"])))
        vpk = float(c["v_north"][k]) / FT
        lat_end = float(c["north"][-1]) / NMI
        ve = float(np.max(np.abs(c["v_east"]))) / FT
        lon_ratio = float(np.max(np.abs(c["east"]) / np.maximum(p_rate * t8, p_floor)))
        v1 = _factor_verdict(vpk, -4.0)
        v2 = _factor_verdict(abs(lat_end), 1.0)
        exceed = ve > v_lim / FT and lon_ratio > 1.0
        parts = [v1 == "agrees", v2 == "agrees", exceed]
        verdict = "agrees" if all(parts) else ("partly" if any(parts) else "differs")
        out.append(
            ThesisClaim(
                "all_gyro_84min",
                "All gyro errors, 84 min: north velocity peaks about -4 ft/s near 1 hr, latitude "
                "error about 1 nmi; east velocity and longitude exceed the spec.",
                "gyro (every term at tolerance), 84-min profile",
                {
                    "v_north_peak_ft_s": vpk,
                    "v_north_peak_time_min": float(t8[k] / 60.0),
                    "lat_error_final_nmi": lat_end,
                    "v_east_max_ft_s": ve,
                    "lon_over_limit_max": lon_ratio,
                },
                verdict,
                f"linerr's north velocity error peaks at {vpk:+.2f} ft/s at {t8[k] / 60:.0f} min "
                f"and the latitude error ends at {lat_end:+.2f} nmi; east velocity reaches "
                f"{ve:.2f} ft/s and longitude {lon_ratio:.2f} x the 1 nmi/hr limit"
                + (
                    "."
                    if all(parts)
                    else " - differences of size follow from the reconstructed profile and the "
                    "thesis's unstated term signs, which decide how the axes' errors add."
                ),
            )
        )
    return out


def _accel_bias_dominant(ctx: ClaimContext) -> list[ThesisClaim]:
    """Accelerometer bias dominant, misalignment offsetting it."""
    b = ctx.budget_30
    case = ctx.case
    out: list[ThesisClaim] = []
    # 8. accelerometer: bias dominant, misalignment offsets it in v_east (~1/6, opposite sign)
    if _has(b, "accel.bias") and _has(b, "accel.misalignment"):
        cb, cm = case("accel.bias"), case("accel.misalignment")
        ratio = float(cm["v_east"][-1] / cb["v_east"][-1])
        others = [
            g
            for g in ("accel.scale_factor", "accel.nonlinearity", "accel.cross_coupling")
            if _has(b, g)
        ]
        small = max((_rms(case(g)["horizontal_position"]) for g in others), default=0.0)
        rb = _rms(cb["horizontal_position"])
        ok_small = small < 0.25 * rb
        v = (
            "agrees"
            if (ok_small and _factor_verdict(ratio, -1 / 6) == "agrees")
            else ("partly" if ok_small else "differs")
        )
        out.append(
            ThesisClaim(
                "accel_bias_dominant",
                "Accelerometer: bias dominant, misalignment offsets it in east velocity (about "
                "1/6 the size, opposite sign); scale factor, cross-coupling, nonlinearity small.",
                "accel term groups at tolerance, 30 min",
                {
                    "v_east_final_ratio_misalignment_over_bias": ratio,
                    "largest_other_over_bias_horizontal_rms": small / rb
                    if rb > 0
                    else float("nan"),
                },
                v,
                f"Scale factor, cross-coupling and nonlinearity stay below "
                f"{100 * small / rb:.0f} % of the bias's horizontal error, but the misalignment's "
                f"east velocity is {ratio:+.2f} x the bias's: in level flight a 5e-5 rad "
                "misalignment against 1 g is 49 ug, the same size as the 50 ug bias, so its size "
                "and sign follow from the unstated sign convention of the thesis's terms, not "
                "from the dynamics.",
            )
        )
    return out


def _accel_meets_spec(ctx: ClaimContext) -> list[ThesisClaim]:
    """Accelerometer errors alone meet the spec."""
    t = ctx.time
    case = ctx.case
    meets = ctx.meets
    worst_time = ctx.worst_time
    out: list[ThesisClaim] = []
    # 9. accel errors alone meet the spec; 10. halving every error meets it; gyro > accel
    ca = case("accel")
    vmax, vr, pr = meets(ca, t)
    out.append(
        ThesisClaim(
            "accel_meets_spec",
            "Accelerometer errors alone meet the spec (<= 1 nmi/hr, <= 3 ft/s).",
            "accel (every term at tolerance), 30 min",
            {"velocity_max_ft_s": vmax / FT, "position_over_limit_max": pr},
            "agrees" if (vr <= 1.0 and pr <= 1.0) else "differs",
            f"Peak horizontal velocity error {vmax / FT:.2f} ft/s and at most {pr:.2f} x the "
            "position limit: "
            + (
                "within the spec."
                if vr <= 1 and pr <= 1
                else f"outside it (worst at {worst_time(ca, t):.0f} s, where the limit is "
                "max(1 nmi/hr x t, 0.1 nmi)); linerr's accelerometer bias and misalignment add "
                "where the thesis's offset each other (see Table V)."
            ),
        )
    )
    return out


def _halved_meets_spec(ctx: ClaimContext) -> list[ThesisClaim]:
    """Every error halved meets the spec; gyro matters more than accel."""
    t = ctx.time
    case = ctx.case
    meets = ctx.meets
    out: list[ThesisClaim] = []
    ca = case("accel")
    ch = case("all_halved")
    vmax, vr, pr = meets(ch, t)
    g_rms = _rms(case("gyro")["horizontal_position"])
    a_rms = _rms(ca["horizontal_position"])
    ok = vr <= 1.0 and pr <= 1.0 and g_rms > a_rms
    out.append(
        ThesisClaim(
            "halved_meets_spec",
            "Halving every sensor error meets the spec; gyro errors matter more than "
            "accelerometer errors.",
            "all_halved (every term at 50 %), and gyro vs accel horizontal RMS, 30 min",
            {
                "velocity_max_ft_s": vmax / FT,
                "position_over_limit_max": pr,
                "gyro_over_accel_horizontal_rms": g_rms / a_rms if a_rms > 0 else float("nan"),
            },
            "agrees" if ok else ("partly" if (vr <= 1 and pr <= 1) or g_rms > a_rms else "differs"),
            f"With every term halved the peak velocity error is {vmax / FT:.2f} ft/s and the "
            f"position error at most {pr:.2f} x its limit; gyro errors give {g_rms / a_rms:.1f} x "
            "the accelerometers' horizontal RMS error"
            + (
                "."
                if g_rms > a_rms
                else ", the reverse of the thesis's ranking, because linerr's accelerometer bias "
                "and misalignment add instead of offsetting."
            ),
        )
    )
    return out


def _tables_iv_v(ctx: ClaimContext) -> list[ThesisClaim]:
    """Tables IV and V (percent change with a term group halved)."""
    b = ctx.budget_30
    out: list[ThesisClaim] = []
    # 11. Tables IV and V
    tables = b.thesis_tables()
    thesis_iv = {
        "lon": {
            "gyro.bias": 12.3,
            "gyro.misalignment": 41.3,
            "gyro.scale_factor": 43.2,
            "gyro.random_walk": 0.0,
        },
        "lat": {
            "gyro.bias": 56.4,
            "gyro.misalignment": 5.5,
            "gyro.scale_factor": 4.5,
            "gyro.random_walk": 0.0,
        },
        "v_north": {
            "gyro.bias": 51.1,
            "gyro.misalignment": 7.4,
            "gyro.scale_factor": 7.4,
            "gyro.random_walk": 0.0,
        },
        "v_east": {
            "gyro.bias": 10.5,
            "gyro.misalignment": 42.0,
            "gyro.scale_factor": 36.8,
            "gyro.random_walk": 0.0,
        },
    }
    thesis_v = {
        "lat": {"accel.bias": 27.0, "accel.misalignment": 27.0},
        "v_north": {"accel.bias": 27.0, "accel.misalignment": 27.0},
        "lon": {"accel.bias": 1000.0, "accel.misalignment": 1000.0},
        "v_east": {"accel.bias": 800.0, "accel.misalignment": 800.0},
    }
    for key, ref, title in (
        ("table_iv_gyro", thesis_iv, "Table IV (gyro terms halved, % change at 30 min)"),
        ("table_v_accel", thesis_v, "Table V (accelerometer terms halved, % change at 30 min)"),
    ):
        if key not in tables:
            continue
        tb = tables[key].to_dict()
        nums: dict[str, float] = {}
        close = 0
        total = 0
        for o, cols in ref.items():
            for col, th in cols.items():
                val = tb["rows"].get(o, {}).get(col)
                if val is None:
                    continue
                nums[f"{o}[{col}]"] = abs(float(val))
                total += 1
                close += int(abs(abs(float(val)) - th) <= 15.0)
        out.append(
            ThesisClaim(
                key,
                title
                + ": "
                + "; ".join(
                    f"{o} " + " / ".join(f"{c.split('.')[-1]} {v:g}" for c, v in cols.items())
                    for o, cols in ref.items()
                ),
                "linerr's sensitivity table (magnitudes of the percent change)",
                nums,
                "agrees" if close == total else ("partly" if close >= total / 2 else "differs"),
                f"{close} of {total} entries are within 15 percentage points of the thesis; "
                "a halved term changes each error by its share of the total, so the table follows "
                "the balance of the terms, which in linerr is set by the reconstructed profile "
                "and the stated term signs"
                + (
                    " (for accelerometer bias and misalignment linerr finds equal, adding "
                    "contributions, hence -25 % each, where the thesis's offsetting terms gave "
                    "-1000 % and -800 %)."
                    if key == "table_v_accel"
                    else "."
                ),
            )
        )
    return out


_THESIS_STRUCTURE_V_NORTH = -18.0 * FT  # m/s, about -18 ft/s after 30 min (ideal sensors)
_THESIS_STRUCTURE_LAT = 3.6 * NMI  # m, about 3.6 nmi (the sign is not legible)


def _structural_modes(ctx: ClaimContext) -> list[ThesisClaim]:
    """Structural modes with ideal sensors: the structure module's result at the station."""
    claim = (
        "Structural modes with ideal sensors: north velocity error about -18 ft/s, latitude "
        "error about 3.6 nmi after 30 min."
    )
    cases = {c.coupling: c for c in (ctx.structure or ())}
    if "additive" not in cases:
        return [
            ThesisClaim(
                "structural_modes",
                claim,
                "structural-mode cases not run (linerr validate runs them unless structure is off)",
                {},
                "not compared",
                "The validation's structural-mode cases were not run, so this claim is not "
                "compared.",
            )
        ]
    add = cases["additive"]
    numbers: dict[str, float] = {"station_m": float(add.station)}
    for coupling, c in cases.items():
        numbers[f"v_north_final_ft_s[{coupling}]"] = c.final["v_north"] / FT
        numbers[f"lat_final_nmi[{coupling}]"] = c.final["lat"] / NMI
        explained = c.explained.get("first", {}).get("lat")
        if explained is not None:
            numbers[f"lat_explained_first_order[{coupling}]"] = float(explained)
    vn, lat = add.final["v_north"], add.final["lat"]
    v1 = _factor_verdict(vn, _THESIS_STRUCTURE_V_NORTH)
    v2 = _factor_verdict(abs(lat), _THESIS_STRUCTURE_LAT)
    verdicts = (v1, v2)
    if all(v == "agrees" for v in verdicts):
        verdict = "agrees"
    elif any(v in ("agrees", "same order") for v in verdicts):
        verdict = "partly" if "agrees" in verdicts else "same order"
    else:
        verdict = "differs"
    kin = cases.get("kinematic")
    kin_text = (
        f"; with the instruments turning with the local slope (kinematic coupling) it is "
        f"{kin.final['v_north'] / FT:+.2g} ft/s and {kin.final['lat'] / NMI:+.2g} nmi"
        if kin is not None
        else ""
    )
    explained = add.explained.get("first", {}).get("lat")
    expl_text = (
        f"; the first-order linear bending inputs explain {100 * explained:.2f} % of its "
        "latitude error"
        if explained is not None
        else ""
    )
    return [
        ThesisClaim(
            "structural_modes",
            claim,
            f"linerr.structure: default fuselage modes sensed at {add.station:g} m aft of the "
            "nose, bent run minus rigid run, ideal sensors (the validation's structural cases)",
            numbers,
            verdict,
            f"With the thesis's rigid-body-plus-bending (additive) sensing the north velocity "
            f"error is {vn / FT:+.2f} ft/s and the latitude error {lat / NMI:+.3f} nmi at the end"
            + expl_text
            + kin_text
            + ". The additive error follows the first mode's slope at the instrument station, "
            "small near the c.g. and changing sign across it (docs/structure.md); the thesis "
            "gives neither its F-4 model's modes nor the instrument station, so its figures are "
            "matched in kind (north velocity and latitude errors from bending alone, their size "
            "set by the station), not in size.",
        )
    ]


ClaimFunction = Callable[[ClaimContext], list[ThesisClaim]]

CLAIMS: tuple[ClaimFunction, ...] = (
    _gyro_bias_ramps,
    _gyro_group_dominance,
    _gyro_scale_factor_steps,
    _gyro_random_walk,
    _all_gyro_84min,
    _accel_bias_dominant,
    _accel_meets_spec,
    _halved_meets_spec,
    _tables_iv_v,
    _structural_modes,
)
"""The claim functions in report order; each returns its claims (none when the scenario lacks
the terms it needs)."""


def thesis_claims(
    budget_30: Any,
    budget_84: Any | None,
    trajectory_30: Any,
    limits: Mapping[str, Any],
    structure: Sequence[Any] | None = None,
) -> list[ThesisClaim]:
    """Evaluate the thesis's claims (:data:`CLAIMS`).

    Parameters
    ----------
    budget_30 : ErrorBudget
        The scenario's budget on the 30-min trajectory.
    budget_84 : ErrorBudget or None
        The budget on the 84-min trajectory (claims on it are skipped when None).
    trajectory_30 : Trajectory
        For the segment spans (snap rolls, loiter).
    limits : mapping
        ``{"position_rate": m/s, "position_floor": m, "velocity": m/s}`` (the thesis's spec by
        default: 1 nmi/hr, 0.1 nmi, 3 ft/s).
    structure : sequence of StructuralCase, optional
        The validation's structural-mode cases; the structural-modes claim compares them (it
        says "not compared" without them).

    Returns
    -------
    list of ThesisClaim
        Empty when the budget lacks gyro or accelerometer terms.
    """
    if not (_has(budget_30, "gyro") and _has(budget_30, "accel")):
        return []
    ctx = ClaimContext(
        budget_30=budget_30,
        budget_84=budget_84,
        segments=list(getattr(trajectory_30, "segments", ())),
        v_lim=float(limits.get("velocity", 3.0 * FT)),
        p_rate=float(limits.get("position_rate", NMI / HOUR)),
        p_floor=float(limits.get("position_floor", 0.1 * NMI)),
        structure=structure,
    )
    out: list[ThesisClaim] = []
    for claim in CLAIMS:
        out.extend(claim(ctx))
    return out
