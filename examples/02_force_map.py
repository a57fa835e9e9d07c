"""Force map of the front leg at 2 m/s and a design comparison (thesis 5.1, fig. 5-4).

Tests a 500 x 500 grid of body forces against the SDFE of ~400 configurations along the stride
(in the C++ core), prints the map's metrics and the maximum-speed estimate (the speed at which the
propulsive area vanishes), compares the leg with a variant carrying 100 g more near the foot, and
saves the weighted map as force_map.png in the current directory.
"""

from __future__ import annotations

import strideplan as sp
from strideplan import plot, studies
from strideplan.forcemap import max_speed

leg = sp.Leg.front()
heavier = studies.add_point_mass(leg, 0.1)  # +100 g near the foot
study = studies.compare_designs(leg, heavier, velocity=2.0, progress=False)
fm = study.maps[0]  # the leg's map on the grid common to both designs
print(f"envelope area: {fm.envelope_area:.4g} N^2")
print(f"propulsive area: {fm.propulsive_area:.4g} N^2")
print(f"vertical impulse: {fm.vertical_impulse:.4g} N s")
print(f"maximum speed estimate: {max_speed(leg):.2f} m/s")
for row in study.rows:
    print(
        f"{row['design']:>20}: propulsive area {row['propulsive_area']:.4g}, "
        f"max speed {row['max_speed_estimate']:.4g}"
    )

plot.plot_force_map(fm, "force_map.png")
print("figure: force_map.png")
