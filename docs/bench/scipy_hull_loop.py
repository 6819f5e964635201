# Reference scipy implementation of the hull route of the Fig 3.2 sweep, for timing against
# `cargo bench -p tiltlab-polytope --bench polytope -- fig_3_2_sweep_hull` (61x61, 1 thread).
# Run: python3 docs/bench/scipy_hull_loop.py [--repeat K]
#
# Per cell, as the Rust bench does (`presets::hexarotor_table_2_1_params` ->
# `zonotope::unconstrained_polytope_hull` -> volume): the Table 2.1 hexarotor's force matrix
# F (thesis eq 2.2a: column i = c_f z_Pi, z_Pi = R_z(az_i) R_y(beta) R_x((-1)^(i+1) alpha) e3,
# az_i = i 2pi/6, cant sign -1 for even i as `tiltlab_model::platform::cant_sign`), the
# generators g_i = u_max F e_i, the 2^6 = 64 subset sums (mask bit k -> generator k, as
# `zonotope::subset_sums`), then `scipy.spatial.ConvexHull(points).volume` (Qhull). Degenerate
# cells (flat point sets, alpha = 0 or 180 deg) raise QhullError and count as volume 0, like the
# Rust flat polytopes. Nothing is validated here: this is the "per-cell scipy loop" the speed
# target is measured against.
import math
import sys
import time

import numpy as np
from scipy.spatial import ConvexHull
from scipy.spatial import QhullError

N_ROTORS = 6
C_F = 1.5e-3  # TABLE_2_1_CF, N/Hz^2
U_MAX = 108.0 * 108.0  # TABLE_2_1_UMAX, Hz^2
CELLS = 61  # the bench grid: alpha in [0, 180] deg, beta in [-90, 90] deg
MASKS = np.array([[(m >> k) & 1 for k in range(N_ROTORS)] for m in range(1 << N_ROTORS)], float)


def rotor_axis(azimuth, dihedral, signed_cant):
    """tiltlab_model::platform::rotor_axis: R_z(azimuth) R_y(dihedral) R_x(signed_cant) e3."""
    sa, ca = math.sin(signed_cant), math.cos(signed_cant)
    sb, cb = math.sin(dihedral), math.cos(dihedral)
    sz, cz = math.sin(azimuth), math.cos(azimuth)
    x, y, z = sb * ca, -sa, cb * ca
    return np.array([cz * x - sz * y, sz * x + cz * y, z])


def subset_sums(alpha, beta):
    """The 64 points of the cell: subset sums of g_i = u_max c_f z_Pi (N)."""
    f = np.empty((3, N_ROTORS))
    for i in range(N_ROTORS):
        az = i * 2.0 * math.pi / N_ROTORS
        sign = -1.0 if i % 2 == 0 else 1.0
        f[:, i] = C_F * rotor_axis(az, beta, sign * alpha)
    gens = (f * U_MAX).T  # 6 x 3
    return MASKS @ gens  # 64 x 3


def cell_volume(alpha, beta):
    try:
        return ConvexHull(subset_sums(alpha, beta)).volume
    except QhullError:
        return 0.0  # flat point set


def exact_volume(alpha, beta):
    """sum_{i<j<k} |det(g_i, g_j, g_k)| (zonotope::zonotope_volume), a cross-check."""
    g = subset_sums(alpha, beta)[[1 << k for k in range(N_ROTORS)]]
    v = 0.0
    for i in range(N_ROTORS):
        for j in range(i + 1, N_ROTORS):
            for k in range(j + 1, N_ROTORS):
                v += abs(np.linalg.det(np.array([g[i], g[j], g[k]])))
    return v


def main():
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 5
    alphas = [math.radians(180.0 * k / (CELLS - 1)) for k in range(CELLS)]
    betas = [math.radians(-90.0 + 180.0 * k / (CELLS - 1)) for k in range(CELLS)]
    cells = [(a, b) for b in betas for a in alphas]  # grid order of `sweep::Grid::cell`
    per_cell = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        total = 0.0
        for a, b in cells:
            total += cell_volume(a, b)
        per_cell.append((time.perf_counter() - t0) / len(cells) * 1e6)
    print(f"scipy ConvexHull per-cell loop, {CELLS}x{CELLS} Fig 3.2 grid: "
          f"{min(per_cell):.1f} us/cell (best of {repeat}; all: "
          + ", ".join(f"{t:.1f}" for t in per_cell) + ")")
    print(f"sum of the grid's volumes: {total:.9e} N^3")
    # the benches' representative cell (ALPHA = 0.6, BETA = 0.2 rad)
    a, b = 0.6, 0.2
    print(f"cell alpha = {a} rad, beta = {b} rad: hull volume {cell_volume(a, b):.15e} N^3, "
          f"exact formula {exact_volume(a, b):.15e} N^3")


if __name__ == "__main__":
    main()
