#!/usr/bin/python3
"""Independent solar positions for tests/sun/solar_fixture.csv.

1200 site/time pairs spread over the globe (uniform on the sphere, plus the
poles and the date line) and over 1950-2030, each with astropy's topocentric
geometric (no refraction) azimuth/elevation of the sun (get_body + AltAz,
pressure 0), cross-checked against PyEphem. Each row carries the Delta T
(TT - UT1) astropy used, so the C++ test compares the astronomy, not the
Delta T model. Before 1960 astropy, like ERFA, knows no UTC: the time is then
UT1 and TT = UT1 + 32.184 s.

    /usr/bin/python3 tests/sun/make_fixture.py > tests/sun/solar_fixture.csv
"""
import math
import sys
import warnings

import ephem
import numpy as np
from astropy import units as u
from astropy.coordinates import AltAz, EarthLocation, get_body
from astropy.time import Time
from astropy.utils import iers

iers.conf.auto_download = False
iers.conf.iers_degraded_accuracy = "warn"
warnings.simplefilter("ignore")

rng = np.random.default_rng(20240611)
n = 1200
lat = np.degrees(np.arcsin(rng.uniform(-1, 1, n)))
lon = rng.uniform(-180, 180, n)
lat[:6] = [90, -90, 89.99, -89.99, 0, 0]
lon[6:12] = [180, -180, 179.999, -179.999, 180, -180]
height = rng.uniform(0, 3000, n)
start = Time("1950-01-01T00:00:00", scale="utc").unix
end = Time("2030-12-31T23:59:59", scale="utc").unix
unix = np.round(rng.uniform(start, end, n))
t = Time(unix, format="unix", scale="utc")
pre_utc = t.datetime64 < np.datetime64("1960-01-01")
dut1 = np.where(pre_utc, 0.0, rng.uniform(-0.9, 0.9, n))
t.delta_ut1_utc = dut1

loc = EarthLocation.from_geodetic(lon * u.deg, lat * u.deg, height * u.m)
sun = get_body("sun", t, loc)
altaz = sun.transform_to(AltAz(obstime=t, location=loc, pressure=0 * u.hPa))
delta_t = ((t.tt.jd1 - t.ut1.jd1) + (t.tt.jd2 - t.ut1.jd2)) * 86400.0


def unit(az_deg, el_deg):
    az, el = math.radians(az_deg), math.radians(el_deg)
    return np.array([math.cos(el) * math.sin(az), math.cos(el) * math.cos(az), math.sin(el)])


worst = 0.0
print("time_utc,latitude_deg,longitude_deg,height_m,delta_t_s,azimuth_deg,elevation_deg")
for i in range(n):
    iso = t[i].isot + "Z"
    az, el = altaz.az[i].deg, altaz.alt[i].deg
    # PyEphem takes its date as UT (UT1) and applies its own Delta T.
    obs = ephem.Observer()
    obs.lat, obs.lon, obs.elevation = str(lat[i]), str(lon[i]), float(height[i])
    obs.pressure = 0
    obs.date = ephem.Date(t[i].ut1.datetime)
    s = ephem.Sun(obs)
    d = np.dot(unit(az, el), unit(math.degrees(s.az), math.degrees(s.alt)))
    worst = max(worst, math.degrees(math.acos(min(1.0, d))))
    print(f"{iso},{lat[i]:.6f},{lon[i]:.6f},{height[i]:.2f},{delta_t[i]:.4f},{az:.7f},{el:.7f}")
print(f"astropy vs PyEphem: largest angle {worst:.5f} deg over {n} rows", file=sys.stderr)
if worst > 0.003:
    sys.exit("astropy and PyEphem disagree by more than 0.003 deg")
