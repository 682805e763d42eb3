"""Units a tunnel channel may be calibrated in, per role, and the factor to SI (REP-103).

A channel's unit is never assumed: the channel map names it, and it must be one this table knows
for the channel's role (a velocity channel in 'deg' is refused). SI inside: gust angle in rad,
velocities in m/s, pressure in Pa, rates in Hz.
"""
import math

#: role -> {unit: factor to the role's SI unit}
UNITS = {
    'gust_angle': {'rad': 1.0, 'deg': math.pi / 180.0, 'mrad': 1e-3},
    'ldv_velocity': {'m/s': 1.0, 'mm/s': 1e-3, 'um/s': 1e-6, 'in/s': 0.0254},
    'reference': {'m/s': 1.0, 'mm/s': 1e-3, 'm/s^2': 1.0, 'g': 9.80665, 'N': 1.0, 'V': 1.0, 'rad': 1.0,
                  'deg': math.pi / 180.0},
    'airspeed': {'m/s': 1.0, 'Pa': 1.0, 'kPa': 1e3, 'mbar': 100.0, 'inH2O': 249.08891},
    'cylinder_rate': {'Hz': 1.0, 'rpm': 1.0 / 60.0, 'rad/s': 1.0 / (2.0 * math.pi)},
    'point_index': {'1': 1.0},
    'other': {'V': 1.0, 'm/s': 1.0, 'Pa': 1.0, 'Hz': 1.0, 'rad': 1.0, 'm': 1.0, 'K': 1.0, '1': 1.0},
}

#: role -> the SI unit its values are published in
SI = {'gust_angle': 'rad', 'ldv_velocity': 'm/s', 'reference': None, 'airspeed': 'm/s', 'cylinder_rate': 'Hz',
      'point_index': '1', 'other': None}

PRESSURE_UNITS = ('Pa', 'kPa', 'mbar', 'inH2O')


def si_unit(role: str, unit: str) -> str:
    """The SI unit the values of a channel end up in (airspeed from a pitot pressure: m/s)."""
    if SI[role] is not None:
        return SI[role]
    return {'mm/s': 'm/s', 'g': 'm/s^2', 'deg': 'rad'}.get(unit, unit)


def factor(role: str, unit: str) -> float:
    """SI factor of unit for role; KeyError naming the known units if it is not one of them."""
    try:
        return UNITS[role][unit]
    except KeyError:
        raise KeyError(f"unit {unit!r} is not one of the units of a {role} channel: "
                       f"{', '.join(UNITS[role])}") from None


def airspeed_from_pitot(dp_pa, air_density_kg_m3: float):
    """U = sqrt(2 dp / rho) of a pitot-static pressure difference [Pa] (rig brief); NaN for dp < 0."""
    import numpy as np
    dp = np.asarray(dp_pa, float)
    with np.errstate(invalid='ignore'):
        return np.where(dp >= 0, np.sqrt(2.0 * np.abs(dp) / air_density_kg_m3), np.nan)
