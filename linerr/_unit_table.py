"""pint's answers for the unit strings of the bundled data (generated: do not edit).

Written by ``python tools/unit_table.py``; :func:`linerr.units._unit_info` uses it only
with the pint version and the extra definitions below. Unit string -> (SI value of one
unit, SI signature: sorted (base unit, power) pairs).
"""

PINT_VERSION = "0.25.3"
DEFINITIONS = (
    "ppb = 1e-9",
    "pulse = count = _ = pulses",
    "dph = degree / hour",
    "earth_rate_unit = 15 * degree / hour = eru",
)

UNITS: dict[str, tuple[float, tuple[tuple[str, float], ...]]] = {
    "%": (0.01, ()),
    "1": (1.0, ()),
    "Hz": (1.0, (("second", -1.0),)),
    "arcsec": (4.84813681109536e-06, (("radian", 1.0),)),
    "deg": (0.017453292519943295, (("radian", 1.0),)),
    "deg/hr": (4.84813681109536e-06, (("radian", 1.0), ("second", -1.0))),
    "deg/hr/(deg/s^2)": (0.0002777777777777778, (("second", 1.0),)),
    "deg/hr/g": (4.94372370900905e-07, (("meter", -1.0), ("radian", 1.0), ("second", 1.0))),
    "deg/hr/g^2": (5.041195218559906e-08, (("meter", -2.0), ("radian", 1.0), ("second", 3.0))),
    "deg/s": (0.017453292519943295, (("radian", 1.0), ("second", -1.0))),
    "deg/s^2": (0.017453292519943295, (("radian", 1.0), ("second", -2.0))),
    "deg/sqrt(hr)": (0.0002908882086657216, (("radian", 1.0), ("second", -0.5))),
    "ft": (0.30479999999999996, (("meter", 1.0),)),
    "ft/s": (0.30479999999999996, (("meter", 1.0), ("second", -1.0))),
    "ft/s/sqrt(hr)": (0.0050799999999999994, (("meter", 1.0), ("second", -1.5))),
    "ft/s^2": (0.30479999999999996, (("meter", 1.0), ("second", -2.0))),
    "g": (9.80665, (("meter", 1.0), ("second", -2.0))),
    "m": (1.0, (("meter", 1.0),)),
    "m/s": (1.0, (("meter", 1.0), ("second", -1.0))),
    "m/s/sqrt(hr)": (0.016666666666666666, (("meter", 1.0), ("second", -1.5))),
    "m/s/sqrt(s)": (1.0, (("meter", 1.0), ("second", -1.5))),
    "m/s^2": (1.0, (("meter", 1.0), ("second", -2.0))),
    "mg": (0.00980665, (("meter", 1.0), ("second", -2.0))),
    "min": (60.0, (("second", 1.0),)),
    "nmi": (1852.0, (("meter", 1.0),)),
    "nmi/hr": (0.5144444444444445, (("meter", 1.0), ("second", -1.0))),
    "ppm": (1e-06, ()),
    "pulses/s/g": (0.10197162129779283, (("meter", -1.0), ("second", 1.0))),
    "rad": (1.0, (("radian", 1.0),)),
    "rad/s": (1.0, (("radian", 1.0), ("second", -1.0))),
    "rad/s/(m/s^2)": (1.0, (("meter", -1.0), ("radian", 1.0), ("second", 1.0))),
    "rad/s/(m/s^2)^2": (1.0, (("meter", -2.0), ("radian", 1.0), ("second", 3.0))),
    "rad/s^2": (1.0, (("radian", 1.0), ("second", -2.0))),
    "rad/sqrt(s)": (1.0, (("radian", 1.0), ("second", -0.5))),
    "s": (1.0, (("second", 1.0),)),
    "s/m": (1.0, (("meter", -1.0), ("second", 1.0))),
    "s^2/m": (1.0, (("meter", -1.0), ("second", 2.0))),
    "ug": (9.806649999999999e-06, (("meter", 1.0), ("second", -2.0))),
    "ug/g^2": (1.0197162129779283e-07, (("meter", -1.0), ("second", 2.0))),
    "urad": (1e-06, (("radian", 1.0),)),
}
