# Reference numpy implementation of the exact route of the Fig 3.2 sweep, for timing against
# `cargo bench -p tiltlab-polytope --bench polytope -- fig_3_2_sweep/361x361` (exact V_F).
# Run: python3 docs/bench/numpy_zonotope_volume.py [--repeat K]
#
# Fully vectorised over the 361 x 361 grid (alpha in [0, 180] deg, beta in [-90, 90] deg, the
# figure's grid): the Table 2.1 hexarotor's generators g_i = u_max c_f z_Pi (thesis eq 2.2a:
# z_Pi = R_z(az_i) R_y(beta) R_x(s_i alpha) e3, az_i = i 2 pi / 6, s_i = -1 for even i as
# `tiltlab_model::platform::cant_sign`), then V_F = sum_{i<j<k} |det(g_i, g_j, g_k)|
# (`zonotope::zonotope_volume`) as 20 batched triple products. Best of K runs, per cell.
import itertools
import math
import sys
import time

import numpy as np

N_ROTORS = 6
C_F = 1.5e-3  # TABLE_2_1_CF, N/Hz^2
U_MAX = 108.0 * 108.0  # TABLE_2_1_UMAX, Hz^2
CELLS = 361


def volumes(alpha, beta):
    """V_F (N^3) on the grid: alpha, beta are 2-D arrays (rad) of the same shape."""
    gens = []
    for i in range(N_ROTORS):
        az = i * 2.0 * math.pi / N_ROTORS
        a = (-1.0 if i % 2 == 0 else 1.0) * alpha
        sa, ca = np.sin(a), np.cos(a)
        sb, cb = np.sin(beta), np.cos(beta)
        x, y, z = sb * ca, -sa, cb * ca
        sz, cz = math.sin(az), math.cos(az)
        gens.append(np.stack([cz * x - sz * y, sz * x + cz * y, z], axis=-1) * (C_F * U_MAX))
    v = np.zeros(alpha.shape)
    for i, j, k in itertools.combinations(range(N_ROTORS), 3):
        v += np.abs(np.einsum("...k,...k->...", gens[i], np.cross(gens[j], gens[k])))
    return v


def main():
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 5
    alphas = np.radians(np.linspace(0.0, 180.0, CELLS))
    betas = np.radians(np.linspace(-90.0, 90.0, CELLS))
    beta, alpha = np.meshgrid(betas, alphas, indexing="ij")  # grid order: alpha fastest
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        v = volumes(alpha, beta)
        times.append((time.perf_counter() - t0) / v.size * 1e6)
    print(f"numpy vectorised zonotope formula, {CELLS}x{CELLS} Fig 3.2 grid: "
          f"{min(times):.3f} us/cell (best of {repeat}; all: "
          + ", ".join(f"{t:.3f}" for t in times) + ")")
    print(f"max V_F {v.max():.6f} N^3, sum {v.sum():.9e} N^3")


if __name__ == "__main__":
    main()
