// WGS-84 normal gravity: the magnitude of gravity (gravitation plus the centrifugal
// acceleration of the Earth's rotation) of the reference ellipsoid, for the accelerometer
// calibration's reference g_local (METHOD.md section 1).
#pragma once

namespace physiod::geomag {

// Normal gravity in m/s^2 at geodetic latitude lat_deg (degrees, [-90, 90]) and height_m
// (metres above the WGS-84 ellipsoid): Somigliana's closed formula on the ellipsoid with
// the second-order height correction of NIMA TR8350.2 (eq. 4-3), which is meant for
// heights near the surface: it departs from the exact normal gravity by about 1e-7 m/s^2
// per km of height (3e-7 at 3 km, 1.4e-6 at 20 km; tests/model/geomag_test.cpp).
// 9.7803253359 m/s^2 at the equator, 9.8321849378 at the poles.
// A height above sea level instead is off by the geoid height (up to about 100 m, so up
// to 3e-4 m/s^2). Finite inputs give a finite result; the caller checks the place
// (wmm_field does).
double normal_gravity_mps2(double lat_deg, double height_m);

}  // namespace physiod::geomag
