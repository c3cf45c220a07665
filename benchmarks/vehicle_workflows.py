"""The vehicle damper workflows of papers 003, 004 and 000, each beside the seed's headline figures.

    PYTHONPATH=. python benchmarks/vehicle_workflows.py [--jobs 2] [--seed 2026] [--out results]
    -> results/vehicle.md, vehicle.json, vehicle_*.png                       (about 1-2 min on 2 cores)

1. 003, quarter car: every damping scheme of 003 over 003's two roads (saw-tooth slab at 80 km/h, multi-sine
   rough road at 20 km/h), 003's performance index J_cr = 0.8 J_slab + 0.2 J_rough with
   J = 0.03 s^2 RMS(body acc) + RMS(workspace), RMS over 2-10 s; the best damping ratio and the best cubic
   coefficient as solver problems; the same quantities recomputed from 003's own Tables 2-13.
2. 004, Semar-T 7-DOF: modes, frequency responses, 004's Table 4.2 variations of c_s and k_s evaluated with
   ISO 2631-1 (Wk) on an ISO 8608 road and on 004's 1 Hz sinusoid; bump and cleat responses.
3. 000, the 001 seat on 000's vehicle: the damper magnification sweep 0.2-2.4 against the maximum running
   weighted RMS at the seat, batched and in parallel, and the optimum factor from a solver.
4. 000, ARX and road reconstruction on SYNTHETIC data: forward ARX, inverse ARX and cvxpy-regularised
   reconstruction of the road from noisy body and axle accelerations; correlation with the true road.

Nothing is tuned to land on a seed's number: every setting below is fixed before looking at the result and
stated in the report. One seed (--seed) -> SeedSequence -> one child per workflow.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from scipy.linalg import solve_continuous_lyapunov  # noqa: E402
from scipy.signal import butter, sosfilt  # noqa: E402

from tuner.analysis import road_reconstruction as rr  # noqa: E402
from tuner.analysis.arx import fit_percent, select_order  # noqa: E402
from tuner.io.atomic import atomic_path, atomic_write_text  # noqa: E402
from tuner.models import full_vehicle as fv  # noqa: E402
from tuner.models import quarter_car as qc  # noqa: E402
from tuner.models import seat_on_vehicle as sov  # noqa: E402
from tuner.parallel import make_backend  # noqa: E402
from tuner.problems.vehicle import cubic_damping_problem, damper_factor_problem, damping_ratio_problem  # noqa: E402
from tuner.roads.iso8608 import class_mean, road_time_history  # noqa: E402
from tuner.roads.profiles import CosineBump, RectangularCleat  # noqa: E402
from tuner.solvers import get_solver  # noqa: E402

SEED = 2026

# Paper 003's tables: (parameter, RMS workspace [m], RMS body acc [m/s^2], RMS body jerk [m/s^3]),
# transcribed from the seed; slab road = tables 2, 4, 6, 8, 10, 12; rough road = 3, 5, 7, 9, 11, 13.
TABLES_003 = {
    2: (
        (0, 6.1082e-03, 4.0033e-01, 2.3939e+01),
        (0.1, 3.0244e-03, 3.3769e-01, 2.0843e+01),
        (0.2, 2.3220e-03, 3.9026e-01, 2.4066e+01),
        (0.3, 2.0852e-03, 4.5122e-01, 2.7352e+01),
        (0.4, 1.9665e-03, 5.1260e-01, 3.0313e+01),
        (0.5, 1.8904e-03, 5.7162e-01, 3.2905e+01),
        (0.6, 1.8345e-03, 6.2760e-01, 3.5163e+01),
        (0.7, 1.7905e-03, 6.8070e-01, 3.7136e+01),
        (0.8, 1.7546e-03, 7.3138e-01, 3.8872e+01),
        (0.9, 1.7247e-03, 7.8020e-01, 4.0415e+01),
        (1, 1.6994e-03, 8.2763e-01, 4.1807e+01),
        (1.1, 1.6778e-03, 8.7409e-01, 4.3089e+01),
        (1.2, 1.6590e-03, 9.1988e-01, 4.4302e+01),
        (1.3, 1.6426e-03, 9.6526e-01, 4.5495e+01),
        (1.4, 1.6281e-03, 1.0105e+00, 4.6725e+01),
        (1.5, 1.6152e-03, 1.0557e+00, 4.8058e+01),
        (1.6, 1.6037e-03, 1.1011e+00, 4.9572e+01),
        (1.7, 1.5935e-03, 1.1471e+00, 5.1349e+01),
        (1.8, 1.5845e-03, 1.1940e+00, 5.3470e+01),
        (1.9, 1.5772e-03, 1.2424e+00, 5.6007e+01),
    ),
    3: (
        (0, 8.7632e-02, 5.8369e+00, 9.0480e+01),
        (0.1, 6.1006e-02, 4.3654e+00, 1.1202e+02),
        (0.2, 5.0228e-02, 4.1266e+00, 1.4401e+02),
        (0.3, 4.1406e-02, 3.9941e+00, 1.6289e+02),
        (0.4, 3.4930e-02, 3.9957e+00, 1.7601e+02),
        (0.5, 3.0228e-02, 4.0967e+00, 1.8627e+02),
        (0.6, 2.6740e-02, 4.2616e+00, 1.9495e+02),
        (0.7, 2.4073e-02, 4.4659e+00, 2.0274e+02),
        (0.8, 2.1969e-02, 4.6932e+00, 2.0995e+02),
        (0.9, 2.0264e-02, 4.9324e+00, 2.1677e+02),
        (1, 1.8849e-02, 5.1761e+00, 2.2326e+02),
        (1.1, 1.7651e-02, 5.4188e+00, 2.2945e+02),
        (1.2, 1.6619e-02, 5.6569e+00, 2.3532e+02),
        (1.3, 1.5720e-02, 5.8876e+00, 2.4088e+02),
        (1.4, 1.4926e-02, 6.1094e+00, 2.4611e+02),
        (1.5, 1.4219e-02, 6.3209e+00, 2.5102e+02),
        (1.6, 1.3585e-02, 6.5218e+00, 2.5563e+02),
        (1.7, 1.3015e-02, 6.7120e+00, 2.6000e+02),
        (1.8, 1.2501e-02, 6.8927e+00, 2.6429e+02),
        (1.9, 1.2041e-02, 7.0669e+00, 2.6882e+02),
    ),
    4: (
        (0, 6.1082e-03, 4.0033e-01, 2.3939e+01),
        (0.1, 4.7280e-03, 3.3087e-01, 2.4540e+01),
        (0.2, 4.6639e-03, 3.5573e-01, 2.9203e+01),
        (0.3, 4.5384e-03, 3.8829e-01, 3.3475e+01),
        (0.4, 4.5340e-03, 4.2088e-01, 3.6507e+01),
        (0.5, 4.7772e-03, 4.5959e-01, 4.0035e+01),
        (0.6, 5.1298e-03, 4.9944e-01, 4.3585e+01),
        (0.7, 5.5077e-03, 5.3603e-01, 4.6829e+01),
        (0.8, 5.8690e-03, 5.6960e-01, 4.9897e+01),
        (0.9, 6.3013e-03, 5.9801e-01, 5.2628e+01),
        (1, 6.6930e-03, 6.2429e-01, 5.5022e+01),
        (1.1, 7.1120e-03, 6.4766e-01, 5.7306e+01),
        (1.2, 7.5175e-03, 6.6955e-01, 5.9436e+01),
        (1.3, 7.8962e-03, 6.9065e-01, 6.1412e+01),
        (1.4, 8.1854e-03, 7.1351e-01, 6.3006e+01),
        (1.5, 8.4825e-03, 7.3515e-01, 6.4805e+01),
        (1.6, 8.8169e-03, 7.5491e-01, 6.5483e+01),
        (1.7, 8.9573e-03, 7.8699e-01, 6.7397e+01),
        (1.8, 9.1743e-03, 8.1453e-01, 6.9633e+01),
        (1.9, 9.1827e-03, 8.5815e-01, 7.2598e+01),
    ),
    5: (
        (0, 8.7632e-02, 5.8369e+00, 9.0480e+01),
        (0.1, 7.0569e-02, 4.7338e+00, 1.0574e+02),
        (0.2, 7.0272e-02, 4.7415e+00, 1.4371e+02),
        (0.3, 6.9736e-02, 4.7433e+00, 1.7042e+02),
        (0.4, 6.8903e-02, 4.7399e+00, 2.0553e+02),
        (0.5, 6.7559e-02, 4.7028e+00, 2.2685e+02),
        (0.6, 6.6233e-02, 4.6536e+00, 2.4265e+02),
        (0.7, 6.2534e-02, 4.5736e+00, 2.6851e+02),
        (0.8, 6.1510e-02, 4.5743e+00, 2.8446e+02),
        (0.9, 5.9746e-02, 4.6034e+00, 3.1142e+02),
        (1, 5.8472e-02, 4.6200e+00, 3.3041e+02),
        (1.1, 5.9877e-02, 4.6572e+00, 3.3294e+02),
        (1.2, 5.9719e-02, 4.6763e+00, 3.4448e+02),
        (1.3, 6.0066e-02, 4.7304e+00, 3.5481e+02),
        (1.4, 6.2060e-02, 4.8349e+00, 3.6240e+02),
        (1.5, 6.4476e-02, 4.9285e+00, 3.7112e+02),
        (1.6, 6.6803e-02, 5.0565e+00, 3.7581e+02),
        (1.7, 6.9488e-02, 5.1673e+00, 3.8372e+02),
        (1.8, 7.2919e-02, 5.3541e+00, 3.8745e+02),
        (1.9, 7.5035e-02, 5.5724e+00, 3.8860e+02),
    ),
    6: (
        (0, 6.1082e-03, 4.0033e-01, 2.3939e+01),
        (0.1, 4.5883e-03, 3.4731e-01, 2.2976e+01),
        (0.2, 4.3525e-03, 3.9837e-01, 2.7336e+01),
        (0.3, 4.3626e-03, 4.5243e-01, 3.0525e+01),
        (0.4, 4.2018e-03, 5.0278e-01, 3.5972e+01),
        (0.5, 4.2273e-03, 5.5118e-01, 3.9792e+01),
        (0.6, 4.2614e-03, 5.9478e-01, 4.4141e+01),
        (0.7, 4.3613e-03, 6.3216e-01, 4.8181e+01),
        (0.8, 4.5205e-03, 6.6491e-01, 5.1528e+01),
        (0.9, 4.8017e-03, 6.9016e-01, 5.0941e+01),
        (1, 5.1831e-03, 7.1307e-01, 4.9609e+01),
        (1.1, 5.6671e-03, 7.3611e-01, 4.6766e+01),
        (1.2, 6.1817e-03, 7.6420e-01, 4.4182e+01),
        (1.3, 6.5862e-03, 7.9547e-01, 4.5380e+01),
        (1.4, 6.9936e-03, 8.2807e-01, 4.6565e+01),
        (1.5, 7.3985e-03, 8.6154e-01, 4.7959e+01),
        (1.6, 7.7998e-03, 8.9424e-01, 4.9530e+01),
        (1.7, 8.2032e-03, 9.2713e-01, 5.1235e+01),
        (1.8, 8.5784e-03, 9.6107e-01, 5.3421e+01),
        (1.9, 8.8966e-03, 1.0022e+00, 5.6221e+01),
    ),
    7: (
        (0, 8.7632e-02, 5.8369e+00, 9.0480e+01),
        (0.1, 6.8648e-02, 4.6175e+00, 1.1000e+02),
        (0.2, 6.9355e-02, 4.7079e+00, 1.5686e+02),
        (0.3, 7.1715e-02, 4.8514e+00, 1.9310e+02),
        (0.4, 7.2457e-02, 4.8690e+00, 2.1327e+02),
        (0.5, 7.2588e-02, 4.8287e+00, 2.1834e+02),
        (0.6, 7.1083e-02, 4.8420e+00, 2.4945e+02),
        (0.7, 7.1018e-02, 4.8389e+00, 2.5397e+02),
        (0.8, 7.1065e-02, 4.8595e+00, 2.5986e+02),
        (0.9, 6.9273e-02, 4.8824e+00, 2.7320e+02),
        (1, 6.9258e-02, 4.9758e+00, 2.8120e+02),
        (1.1, 7.0687e-02, 5.0561e+00, 2.8117e+02),
        (1.2, 7.0421e-02, 5.1614e+00, 2.9006e+02),
        (1.3, 7.0469e-02, 5.2729e+00, 2.9191e+02),
        (1.4, 7.0545e-02, 5.4072e+00, 2.8500e+02),
        (1.5, 7.1132e-02, 5.5160e+00, 2.8812e+02),
        (1.6, 7.0821e-02, 5.7130e+00, 2.9908e+02),
        (1.7, 7.0829e-02, 5.8383e+00, 3.0378e+02),
        (1.8, 7.1054e-02, 5.9788e+00, 3.1103e+02),
        (1.9, 7.1848e-02, 6.1325e+00, 3.0874e+02),
    ),
    8: (
        (0, 6.1082e-03, 4.0033e-01, 2.3939e+01),
        (5, 4.8733e-03, 3.1211e-01, 2.0281e+01),
        (10, 4.6325e-03, 3.1534e-01, 2.3323e+01),
        (15, 4.2979e-03, 3.2433e-01, 2.6094e+01),
        (20, 3.9962e-03, 3.3642e-01, 2.8359e+01),
        (25, 3.7503e-03, 3.5054e-01, 3.0573e+01),
        (30, 3.5469e-03, 3.6503e-01, 3.2519e+01),
        (35, 3.3759e-03, 3.7896e-01, 3.4161e+01),
        (40, 3.2322e-03, 3.9228e-01, 3.5575e+01),
        (45, 3.1109e-03, 4.0504e-01, 3.6868e+01),
    ),
    9: (
        (0, 8.7632e-02, 5.8369e+00, 9.0480e+01),
        (5, 5.7725e-02, 4.6426e+00, 1.7503e+02),
        (10, 4.6631e-02, 4.5206e+00, 1.9388e+02),
        (15, 3.9985e-02, 4.5507e+00, 2.1128e+02),
        (20, 3.5347e-02, 4.6346e+00, 2.2604e+02),
        (25, 3.2359e-02, 4.7807e+00, 2.3873e+02),
        (30, 3.0011e-02, 4.9078e+00, 2.4303e+02),
        (35, 2.8279e-02, 5.0660e+00, 2.5565e+02),
        (40, 2.6964e-02, 5.2383e+00, 2.7075e+02),
        (45, 2.5666e-02, 5.3538e+00, 2.7862e+02),
    ),
    10: (
        (0, 6.1082e-03, 4.0033e-01, 2.3939e+01),
        (0.1, 4.6410e-03, 3.1926e-01, 1.9421e+01),
        (0.2, 4.3579e-03, 3.1790e-01, 1.9986e+01),
        (0.3, 4.1401e-03, 3.2021e-01, 2.0725e+01),
        (0.4, 3.9630e-03, 3.2410e-01, 2.1550e+01),
        (0.5, 3.8157e-03, 3.2890e-01, 2.2419e+01),
        (0.6, 3.6910e-03, 3.3428e-01, 2.3308e+01),
        (0.7, 3.5837e-03, 3.4003e-01, 2.4206e+01),
        (0.8, 3.4904e-03, 3.4601e-01, 2.5104e+01),
        (0.9, 3.4082e-03, 3.5214e-01, 2.5999e+01),
        (1, 3.3353e-03, 3.5835e-01, 2.6888e+01),
        (1.1, 3.2702e-03, 3.6460e-01, 2.7771e+01),
        (1.2, 3.2118e-03, 3.7085e-01, 2.8646e+01),
        (1.3, 3.1590e-03, 3.7710e-01, 2.9513e+01),
        (1.4, 3.1112e-03, 3.8331e-01, 3.0373e+01),
        (1.5, 3.0678e-03, 3.8948e-01, 3.1225e+01),
        (1.6, 3.0282e-03, 3.9560e-01, 3.2071e+01),
        (1.7, 2.9921e-03, 4.0167e-01, 3.2909e+01),
        (1.8, 2.9591e-03, 4.0768e-01, 3.3740e+01),
        (1.9, 2.9289e-03, 4.1363e-01, 3.4564e+01),
        (2, 2.9012e-03, 4.1951e-01, 3.5382e+01),
        (2.1, 2.8758e-03, 4.2533e-01, 3.6194e+01),
        (2.2, 2.8525e-03, 4.3109e-01, 3.7000e+01),
        (2.3, 2.8312e-03, 4.3678e-01, 3.7800e+01),
        (2.4, 2.8117e-03, 4.4241e-01, 3.8594e+01),
        (2.5, 2.7937e-03, 4.4797e-01, 3.9382e+01),
        (2.6, 2.7774e-03, 4.5347e-01, 4.0165e+01),
        (2.7, 2.7624e-03, 4.5891e-01, 4.0942e+01),
        (2.8, 2.7487e-03, 4.6428e-01, 4.1713e+01),
        (2.9, 2.7362e-03, 4.6959e-01, 4.2479e+01),
        (3, 2.7248e-03, 4.7485e-01, 4.3240e+01),
    ),
    11: (
        (0, 8.7632e-02, 5.8369e+00, 9.0480e+01),
        (0.1, 4.9957e-02, 4.1637e+00, 2.0503e+02),
        (0.2, 4.2887e-02, 4.0214e+00, 2.3290e+02),
        (0.3, 3.9382e-02, 3.9765e+00, 2.4578e+02),
        (0.4, 3.7096e-02, 3.9654e+00, 2.5419e+02),
        (0.5, 3.5379e-02, 3.9697e+00, 2.6080e+02),
        (0.6, 3.3991e-02, 3.9824e+00, 2.6654e+02),
        (0.7, 3.2821e-02, 4.0001e+00, 2.7180e+02),
        (0.8, 3.1809e-02, 4.0209e+00, 2.7669e+02),
        (0.9, 3.0917e-02, 4.0437e+00, 2.8129e+02),
        (1, 3.0120e-02, 4.0676e+00, 2.8563e+02),
        (1.1, 2.9401e-02, 4.0923e+00, 2.8972e+02),
        (1.2, 2.8746e-02, 4.1174e+00, 2.9360e+02),
        (1.3, 2.8144e-02, 4.1425e+00, 2.9729e+02),
        (1.4, 2.7588e-02, 4.1678e+00, 3.0082e+02),
        (1.5, 2.7070e-02, 4.1929e+00, 3.0422e+02),
        (1.6, 2.6587e-02, 4.2179e+00, 3.0751e+02),
        (1.7, 2.6132e-02, 4.2428e+00, 3.1072e+02),
        (1.8, 2.5704e-02, 4.2676e+00, 3.1387e+02),
        (1.9, 2.5298e-02, 4.2922e+00, 3.1698e+02),
        (2, 2.4911e-02, 4.3167e+00, 3.2006e+02),
        (2.1, 2.4543e-02, 4.3410e+00, 3.2311e+02),
        (2.2, 2.4190e-02, 4.3651e+00, 3.2612e+02),
        (2.3, 2.3851e-02, 4.3891e+00, 3.2909e+02),
        (2.4, 2.3525e-02, 4.4127e+00, 3.3198e+02),
        (2.5, 2.3210e-02, 4.4361e+00, 3.3476e+02),
        (2.6, 2.2907e-02, 4.4590e+00, 3.3740e+02),
        (2.7, 2.2613e-02, 4.4815e+00, 3.3985e+02),
        (2.8, 2.2329e-02, 4.5033e+00, 3.4206e+02),
        (2.9, 2.2054e-02, 4.5245e+00, 3.4397e+02),
        (3, 2.1788e-02, 4.5449e+00, 3.4554e+02),
    ),
    12: (
        (0, 6.1082e-03, 4.0033e-01, 2.3939e+01),
        (0.1, 5.2647e-03, 3.4209e-01, 2.1562e+01),
        (0.2, 4.9200e-03, 3.1744e-01, 1.9930e+01),
        (0.3, 4.9388e-03, 3.1939e-01, 2.0686e+01),
        (0.4, 4.9443e-03, 3.1904e-01, 2.0949e+01),
        (0.5, 5.0762e-03, 3.4518e-01, 2.7187e+01),
        (0.6, 4.9248e-03, 3.1807e-01, 2.2344e+01),
        (0.7, 4.9518e-03, 3.2620e-01, 2.4667e+01),
        (0.8, 4.9335e-03, 3.1755e-01, 2.2325e+01),
        (0.9, 4.9713e-03, 3.4514e-01, 3.0539e+01),
        (1, 5.0235e-03, 3.5541e-01, 3.3362e+01),
        (1.1, 5.2746e-03, 3.7229e-01, 3.8027e+01),
        (1.2, 5.0728e-03, 3.3736e-01, 3.0112e+01),
        (1.3, 5.2498e-03, 3.7477e-01, 3.8945e+01),
        (1.4, 5.2210e-03, 3.6215e-01, 3.6522e+01),
        (1.5, 5.2910e-03, 3.6247e-01, 3.6890e+01),
        (1.6, 5.1961e-03, 3.8263e-01, 4.0496e+01),
        (1.7, 5.0972e-03, 3.6561e-01, 3.7273e+01),
        (1.8, 5.3584e-03, 3.8659e-01, 4.3614e+01),
        (1.9, 5.2318e-03, 3.9821e-01, 4.5698e+01),
    ),
    13: (
        (0, 8.7632e-02, 5.8369e+00, 9.0480e+01),
        (0.1, 6.4679e-02, 4.3869e+00, 1.6201e+02),
        (0.2, 6.0711e-02, 4.2634e+00, 2.3826e+02),
        (0.3, 5.8446e-02, 4.1521e+00, 2.5300e+02),
        (0.4, 5.2052e-02, 3.8099e+00, 2.9666e+02),
        (0.5, 5.0280e-02, 3.9763e+00, 3.3926e+02),
        (0.6, 4.9515e-02, 3.6663e+00, 2.9680e+02),
        (0.7, 4.7907e-02, 3.7357e+00, 2.6457e+02),
        (0.8, 4.7896e-02, 3.9287e+00, 2.7130e+02),
        (0.9, 4.8185e-02, 3.9840e+00, 3.0849e+02),
        (1, 4.8738e-02, 3.9115e+00, 2.7884e+02),
        (1.1, 5.0541e-02, 3.9196e+00, 3.1308e+02),
        (1.2, 5.4460e-02, 4.1159e+00, 3.9096e+02),
        (1.3, 5.5214e-02, 4.4283e+00, 4.5618e+02),
        (1.4, 5.3625e-02, 4.1655e+00, 3.9699e+02),
        (1.5, 5.5393e-02, 4.3579e+00, 4.0983e+02),
        (1.6, 5.2538e-02, 4.4637e+00, 4.3210e+02),
        (1.7, 5.6167e-02, 4.0911e+00, 3.5076e+02),
        (1.8, 5.3680e-02, 3.8802e+00, 3.1260e+02),
        (1.9, 5.5941e-02, 4.1399e+00, 3.4916e+02),
    ),
}

# scheme -> (003 slab table, 003 rough table, our parameter overrides for value x, grid, unit)
SCHEMES_003 = {
    "passive": (2, 3, lambda x: {"zeta": x}, np.round(np.arange(0, 20) * 0.1, 10), "-"),
    "compression only": (4, 5, lambda x: {"zeta_rebound": 0.0, "zeta_compression": x},
                         np.round(np.arange(0, 20) * 0.1, 10), "-"),
    "rebound only": (6, 7, lambda x: {"zeta_rebound": x, "zeta_compression": 0.0}, np.round(np.arange(0, 20) * 0.1, 10), "-"),
    "position b|z| (our reading of Eq. 18)": (8, 9, lambda x: {"zeta": 0.0, "b_disp": x}, np.arange(0, 50, 5.0), "1/m"),
    "cubic": (10, 11, lambda x: {"zeta": 0.0, "B_cubic": x}, np.round(np.arange(0, 31) * 0.1, 10), "s^2/m^2"),
    "skyhook": (12, 13, lambda x: {"zeta": 0.0, "zeta_sky": x}, np.round(np.arange(0, 20) * 0.1, 10), "-"),
}
SEED_HEADLINES = {
    "003_best_passive_zeta": 0.3, "003_best_cubic_B": 0.7, "000_best_factor": 1.6, "000_reference_zeta": 0.27,
    "000_correlation": 0.87, "004_best_c_s": 900.0, "004_best_k_s": 15000.0,
}


def log(msg: str) -> None:
    print(f"[vehicle] {msg}", flush=True)


def seed_index(table_slab, table_rough, measure="acc"):
    """003's J_cr from its own tables (p = 0.03 s^2 on acceleration or 0.003 s^3 on jerk)."""
    s = np.array(TABLES_003[table_slab]); r = np.array(TABLES_003[table_rough])
    col, p = (2, qc.P_ACC_S2) if measure == "acc" else (3, qc.P_JERK_S3)
    return s[:, 0], 0.8 * (p * s[:, col] + s[:, 1]) + 0.2 * (p * r[:, col] + r[:, 1])


# ------------------------------------------------------------------------------------------------ 003
def lyapunov_check(seq) -> dict:
    """Linear quarter car, zeta 0.3, white road velocity: simulated RMS vs the Lyapunov covariance."""
    q, zeta = 1e-4, 0.3
    m_s, m_u, k_s, k_t = 240.0, 36.0, 16e3, 160e3
    c = zeta * 2 * np.sqrt(k_s * m_s)
    A = np.array([[0, 1, 0, -1], [-k_s / m_s, -c / m_s, 0, c / m_s], [0, 0, 0, 1], [k_s / m_u, c / m_u, -k_t / m_u, -c / m_u]])
    B = np.array([0, 0, -1.0, 0])
    P = solve_continuous_lyapunov(A, -q * np.outer(B, B))
    rows = {"body_acc": [-k_s / m_s, -c / m_s, 0, c / m_s], "workspace": [1, 0, 0, 0], "tyre_force": [0, 0, -k_t, 0]}
    truth = {k: float(np.sqrt(np.array(v) @ P @ np.array(v))) for k, v in rows.items()}
    rng = np.random.default_rng(seq)
    roads = [qc.white_noise_velocity_road(q, 100.01, 1000.0, rng) for _ in range(8)]
    r = qc.simulate_quarter_car(np.repeat(qc.parameter_matrix(zeta=zeta), 8, axis=0), roads, 1000.0, 100.0,
                                tuple(rows))
    sim = {k: float(np.sqrt(np.mean(r[k][:, 5000:] ** 2))) for k in rows}
    return {"zeta": zeta, "intensity_m2_s": q, "realisations": 8, "duration_s": 95.0, "lyapunov": truth,
            "simulated": sim, "deviation_percent": {k: 100 * (sim[k] / truth[k] - 1) for k in rows}}


def run_003(seq, backend) -> dict:
    out = {"schemes": {}}
    for name, (ts, tr, overrides, grid, unit) in SCHEMES_003.items():
        params = np.vstack([qc.parameter_matrix(**overrides(x)) for x in grid])
        res = qc.performance_cost(params)
        res_j = qc.performance_cost(params, measure="jerk")
        slab, rough = res["concrete slab 80 km/h"], res["rough road 20 km/h"]
        sx, sj = seed_index(ts, tr)
        _, sj_jerk = seed_index(ts, tr, "jerk")
        out["schemes"][name] = {
            "unit": unit, "grid": grid.tolist(), "J_m": res["J"].tolist(), "J_jerk_m": res_j["J"].tolist(),
            "slab": {k: slab[k].tolist() for k in ("workspace_rms", "acc_rms", "jerk_rms")},
            "rough": {k: rough[k].tolist() for k in ("workspace_rms", "acc_rms", "jerk_rms")},
            "best": float(grid[int(np.argmin(res["J"]))]), "J_min_m": float(np.min(res["J"])),
            "best_jerk": float(grid[int(np.argmin(res_j["J"]))]),
            "seed_grid": sx.tolist(), "seed_J_m": sj.tolist(), "seed_best": float(sx[int(np.argmin(sj))]),
            "seed_J_min_m": float(np.min(sj)), "seed_best_jerk": float(sx[int(np.argmin(sj_jerk))]),
            "seed_slab": [list(row[1:]) for row in TABLES_003[ts]], "seed_rough": [list(row[1:]) for row in TABLES_003[tr]],
        }
    ref, ref_seed = out["schemes"]["passive"]["J_min_m"], out["schemes"]["passive"]["seed_J_min_m"]
    for d in out["schemes"].values():
        d["PI_min"] = d["J_min_m"] / ref
        d["seed_PI_min"] = d["seed_J_min_m"] / ref_seed
    # the two problems through the solvers (bounds and starts fixed a priori: mid-range starts)
    solved = {}
    children = seq.spawn(3)
    for key, problem in (("zeta", damping_ratio_problem()), ("B_cubic", cubic_damping_problem())):
        runs = {}
        t = time.perf_counter()
        loc = get_solver("local").solve(problem, seed=0, backend=backend)
        runs["local"] = {"x": loc.x[0], "f_m": loc.f, "n_evaluations": loc.n_evaluations, "time_s": loc.time_s,
                         "x0": float(problem.x0[0])}
        child = int(children[len(solved)].generate_state(1)[0])
        ga = get_solver("ga", islands=4, subpopulation=10, generations=8).solve(problem, seed=child, backend=backend)
        runs["ga"] = {"x": ga.x[0], "f_m": ga.f, "n_evaluations": ga.n_evaluations, "time_s": ga.time_s, "seed": child}
        solved[key] = {"problem": problem.name, "bounds": [float(problem.lower[0]), float(problem.upper[0])],
                       "runs": runs, "time_s": time.perf_counter() - t}
    out["solved"] = solved
    out["lyapunov"] = lyapunov_check(children[2])
    base = qc.parameter_matrix()[0]
    out["modes"] = [{"f_hz": f, "zeta": z} for f, z in qc.natural_frequencies(base)]
    return out


def figure_003(d, path):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for ax, name in zip(axes[:2], ("passive", "cubic")):
        s = d["schemes"][name]
        ref, ref_seed = d["schemes"]["passive"]["J_min_m"], d["schemes"]["passive"]["seed_J_min_m"]
        ax.plot(s["grid"], np.array(s["J_m"]) / ref, "o-", label="ours (tuner)")
        ax.plot(s["seed_grid"], np.array(s["seed_J_m"]) / ref_seed, "s--", label="003's tables")
        ax.set_xlabel("damping ratio zeta [-]" if name == "passive" else "cubic coefficient B [s^2/m^2]")
        ax.set_ylabel("performance index PI = J_cr / min J_cr(passive) [-]")
        ax.set_ylim(0.85, 1.6); ax.grid(alpha=0.3); ax.legend(); ax.set_title(f"003 {name} damping")
    f = np.logspace(-1, 1.5, 300)
    for z in (0.1, 0.3, 0.6, 1.0):
        h = qc.frequency_response(qc.parameter_matrix(zeta=z)[0], f, "body_acc") / (2j * np.pi * f)
        axes[2].loglog(f, np.abs(h), label=f"zeta = {z:g}")
    axes[2].set_xlabel("frequency [Hz]"); axes[2].set_ylabel("|body acc / road velocity| [1/s]")
    axes[2].set_title("003 Fig. 5: body acceleration per road velocity"); axes[2].grid(alpha=0.3, which="both")
    axes[2].legend()
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------------------------------------ 004
ROAD_004 = ("C", 60.0)          # ISO 8608 class and speed [km/h] of the random-road comfort evaluation
SINE_004 = (0.075, 1.0, 36.0)   # 004's sinusoid: amplitude [m], frequency [Hz]; our speed [km/h]


def run_004(seq) -> dict:
    rng = np.random.default_rng(seq)
    letter, kmh = ROAD_004
    speed = kmh / 3.6
    left = road_time_history(class_mean(letter), speed, 120.0, 200.0, rng)
    right = road_time_history(class_mean(letter), speed, 120.0, 200.0, rng)
    amp, f_sine, sine_kmh = SINE_004
    vehicles = fv.variation_sweep()
    rows = {}
    for label, veh in vehicles.items():
        c = veh.comfort(left, right)
        rms = veh.periodic_response(left, right, ("pitch_acc", "roll_acc", "susp_FL_disp", "tyre_FL_force"))
        h = {o: float(np.abs(veh.frequency_response([f_sine], o, "both", sine_kmh / 3.6)[0]))
             for o in ("heave_acc", "pitch_acc", "susp_FL_disp")}
        from tuner.signals.weighting import weighting_response
        wk = float(np.abs(weighting_response(f_sine, "wk")))
        bump = veh.respond_to_profiles(CosineBump(0.05, 0.5, 1.0), CosineBump(0.05, 0.5, 1.0), 20 / 3.6, 4.0, 500.0,
                                       outputs=("heave_acc", "pitch_acc", "susp_FL_disp"))
        cleat = veh.respond_to_profiles(RectangularCleat(0.02, 0.1, 1.0), None, 20 / 3.6, 4.0, 500.0,
                                        outputs=("heave_acc", "roll_acc", "susp_FL_disp"))
        rows[label] = {
            "k_s_N_m": veh.p["k_sf"], "c_s_Ns_m": veh.p["c_sf"],
            "random_road": {**c, "pitch_acc_rms_rad_s2": float(np.std(rms["pitch_acc"])),
                            "roll_acc_rms_rad_s2": float(np.std(rms["roll_acc"])),
                            "susp_FL_rms_m": float(np.std(rms["susp_FL_disp"])),
                            "tyre_FL_rms_N": float(np.std(rms["tyre_FL_force"]))},
            "sine": {"heave_acc_amplitude_m_s2": amp * h["heave_acc"], "heave_wrms_m_s2": amp * h["heave_acc"] * wk / np.sqrt(2),
                     "pitch_acc_amplitude_rad_s2": amp * h["pitch_acc"], "susp_FL_amplitude_m": amp * h["susp_FL_disp"]},
            "bump": {"peak_heave_acc_m_s2": float(np.max(np.abs(bump["heave_acc"]))),
                     "peak_pitch_acc_rad_s2": float(np.max(np.abs(bump["pitch_acc"]))),
                     "max_compression_FL_m": float(-np.min(bump["susp_FL_disp"]))},
            "cleat_left": {"peak_heave_acc_m_s2": float(np.max(np.abs(cleat["heave_acc"]))),
                           "peak_roll_acc_rad_s2": float(np.max(np.abs(cleat["roll_acc"]))),
                           "max_compression_FL_m": float(-np.min(cleat["susp_FL_disp"]))},
        }
    best = {}
    for group, key in (("1", "c_s_Ns_m"), ("2", "k_s_N_m")):
        labels = [k for k in rows if k.startswith(group)]
        for crit, get in (("random_road_wrms", lambda r: r["random_road"]["wrms_m_s2"]),
                          ("sine_wrms", lambda r: r["sine"]["heave_wrms_m_s2"])):
            vals = [get(rows[k]) for k in labels]
            best[f"{key}_{crit}"] = rows[labels[int(np.argmin(vals))]][key]
    grid_c = np.arange(500.0, 1701.0, 100.0)
    grid_k = np.arange(12e3, 30001.0, 1500.0)
    surface = np.array([[fv.FullVehicle.with_params(c_s=c, k_s=k).comfort(left, right)["wrms_m_s2"] for c in grid_c]
                        for k in grid_k])
    half = fv.FullVehicle.with_params(**{**vehicles["2a"].p, "m_s": 1200.0})
    load = {"full_1400kg_wrms_m_s2": rows["2a"]["random_road"]["wrms_m_s2"],
            "half_1200kg_wrms_m_s2": half.comfort(left, right)["wrms_m_s2"]}
    modes = [{"f_hz": f, "zeta": z, "dof": d} for f, z, d in fv.DEFAULT_VEHICLE.modes()]
    return {"road": {"class": letter, "speed_kmh": kmh, "duration_s": 120.0, "tracks": "independent left/right"},
            "sine": {"amplitude_m": amp, "frequency_hz": f_sine, "speed_kmh": sine_kmh}, "variations": rows,
            "best": best, "surface": {"c_s_Ns_m": grid_c.tolist(), "k_s_N_m": grid_k.tolist(), "wrms_m_s2": surface.tolist()},
            "load": load, "modes": modes,
            "undamped_hz": fv.DEFAULT_VEHICLE.undamped_natural_frequencies().tolist()}


def figure_004(d, path_frf, path_comfort):
    f = np.logspace(-1, 1.4, 400)
    fig, axes = plt.subplots(2, 4, figsize=(17, 7.5))
    outs = (("heave_acc", "both", "heave acc [m/s^2 per m]"), ("pitch_acc", "both", "pitch acc [rad/s^2 per m]"),
            ("roll_acc", "left", "roll acc, left track [rad/s^2 per m]"), ("susp_FL_disp", "both", "FL suspension travel [m/m]"))
    for row, group in enumerate(("1", "2")):
        for label, veh in fv.variation_sweep().items():
            if not label.startswith(group):
                continue
            tag = f"c_s={veh.p['c_sf']:.0f}" if group == "1" else f"k_s={veh.p['k_sf'] / 1e3:.0f}k"
            for ax, (o, exc, ylabel) in zip(axes[row], outs):
                ax.loglog(f, np.abs(veh.frequency_response(f, o, exc, 36 / 3.6)), label=f"{label}: {tag}")
                ax.set_ylabel(ylabel); ax.set_xlabel("frequency [Hz]"); ax.grid(alpha=0.3, which="both")
        axes[row][0].legend(fontsize=8)
    fig.suptitle("004 Semar-T 7-DOF: frequency responses to road elevation at 36 km/h (variation 1: c_s, 2: k_s)")
    fig.tight_layout()
    with atomic_path(path_frf) as tmp:
        fig.savefig(tmp, dpi=100)
    plt.close(fig)
    s = d["surface"]
    fig, ax = plt.subplots(figsize=(7, 5))
    cs = ax.contourf(np.array(s["c_s_Ns_m"]), np.array(s["k_s_N_m"]) / 1e3, np.array(s["wrms_m_s2"]), 20, cmap="viridis")
    fig.colorbar(cs, label="Wk-weighted RMS heave acceleration at CG [m/s^2]")
    for label, r in d["variations"].items():
        if label == "2b":                              # the same vehicle as 1b
            continue
        ax.plot(r["c_s_Ns_m"], r["k_s_N_m"] / 1e3, "wo", ms=4)
        ax.annotate(label, (r["c_s_Ns_m"], r["k_s_N_m"] / 1e3), color="w", fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("suspension damping c_s per corner [N s/m]"); ax.set_ylabel("suspension stiffness k_s per corner [kN/m]")
    ax.set_title(f"ISO 2631 comfort, ISO 8608 class {d['road']['class']} at {d['road']['speed_kmh']:g} km/h")
    fig.tight_layout()
    with atomic_path(path_comfort) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------------------------------------ 000
ROADS_000 = (("road 1", "C", 50.0), ("road 2", "D", 32.0))    # ISO 8608 class, speed [km/h]
DURATION_000_S = 120.0                                         # 000: 120 s simulations
FS_000 = 200.0
REALISATIONS_000 = 8        # further independent road-2 realisations: how much the optimum depends on the road


def run_000(seq, jobs) -> dict:
    rng = np.random.default_rng(seq)
    roads = [road_time_history(class_mean(c), kmh / 3.6, DURATION_000_S, FS_000, rng) for _, c, kmh in ROADS_000]
    system = sov.SeatOnVehicle()
    timing = {}
    t = time.perf_counter(); serial = sov.damping_sweep(system, roads, backend=make_backend(1))
    timing["sweep_serial_s"] = time.perf_counter() - t
    t = time.perf_counter(); par = sov.damping_sweep(system, roads, backend=make_backend(jobs))
    timing[f"sweep_{jobs}_jobs_s"] = time.perf_counter() - t
    identical = serial.max_running_wrms_m_s2 == par.max_running_wrms_m_s2
    problem = damper_factor_problem(system, [roads[1]])
    res = get_solver("local", max_evaluations=80, min_step=0.005).solve(problem, seed=0, backend=make_backend(jobs))
    truck = sov.damping_sweep(sov.SeatOnVehicle(vehicle=sov.TruckVehicle()), roads, backend=make_backend(jobs))
    _, c2, kmh2 = ROADS_000[1]
    extra = [road_time_history(class_mean(c2), kmh2 / 3.6, DURATION_000_S, FS_000, rng) for _ in range(REALISATIONS_000)]
    t = time.perf_counter()
    many = sov.damping_sweep(system, extra, backend=make_backend(jobs))
    timing["realisations_s"] = time.perf_counter() - t
    f = np.array(many.factors)
    obj = np.array(many.max_running_wrms_m_s2)
    wrms = np.array(many.seat_wrms_m_s2)
    realisations = {"n": REALISATIONS_000, "best_factor_max_running": list(many.best_factor),
                    "best_factor_seat_wrms": [float(f[i]) for i in np.argmin(wrms, axis=1)],
                    "best_factor_of_mean_max_running": float(f[np.argmin(obj.mean(axis=0))]),
                    "best_factor_of_mean_seat_wrms": float(f[np.argmin(wrms.mean(axis=0))]),
                    "mean_max_running_wrms_m_s2": obj.mean(axis=0).tolist(), "mean_seat_wrms_m_s2": wrms.mean(axis=0).tolist()}
    veh = sov.HEYNS_VEHICLE[0]
    lin = qc.parameter_matrix(**dict(zip(qc.PARAMETER_NAMES, veh)), zeta=float(veh[qc.column("zeta_rebound")]
                                                                             + veh[qc.column("zeta_compression")]) / 2)
    return {"roads": [{"name": n, "class": c, "speed_kmh": k} for n, c, k in ROADS_000],
            "duration_s": DURATION_000_S, "fs_hz": FS_000, "vehicle": dict(zip(qc.PARAMETER_NAMES, map(float, veh))),
            "vehicle_modes_mean_damping": [{"f_hz": f, "zeta": z} for f, z in qc.natural_frequencies(lin[0])],
            "sweep": par.to_dict(), "serial_equals_parallel": bool(identical), "timing": timing,
            "solver": {"problem": problem.name, "road": "road 2", "x": res.x[0], "f_m_s2": res.f,
                       "n_evaluations": res.n_evaluations, "time_s": res.time_s, "x0": float(problem.x0[0])},
            "truck": truck.to_dict(), "realisations": realisations}


def figure_000(d, path):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    for ax, key, title in ((axes[0], "sweep", "000's vehicle corner (asymmetric damper)"),
                           (axes[1], "truck", "001's truck (linear, cab suspension)")):
        s = d[key]
        for i, road in enumerate(d["roads"]):
            ax.plot(s["factors"], s["max_running_wrms_m_s2"][i], "o-",
                    label=f"{road['name']}: class {road['class']}, {road['speed_kmh']:g} km/h")
        if key == "sweep":
            ax.plot(s["factors"], d["realisations"]["mean_max_running_wrms_m_s2"], "k^--", ms=4,
                    label=f"road 2, mean of {d['realisations']['n']} more realisations")
        ax.axvline(1.6, color="k", ls=":", label="000's optimum 1.6")
        ax.set_xlabel("damper magnification factor [-]"); ax.set_ylabel("max running wRMS at the seat (Wk, 1 s) [m/s^2]")
        ax.set_title(title); ax.grid(alpha=0.3); ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------------------------------------ ARX
ARX_SETUP = {"road_class": "D", "speed_kmh": 32.0, "fs_hz": 200.0, "identification_s": 60.0, "validation_s": 60.0,
             "n_validation": 5, "noise_fraction": 0.02, "lead_s": 8.0, "highpass_hz": 0.5,
             "grid": {"na": [1, 6], "nb": [1, 6], "nk": [0, 1]}, "refine": 10}


def _measure(road, rng, noise):
    """Body and axle acceleration of 000's vehicle corner on ``road`` (after a lead-in), with sensor noise."""
    fs = road.fs_hz
    n_lead = int(round(ARX_SETUP["lead_s"] * fs))
    inp = sov.lead_in_road(road, ARX_SETUP["lead_s"], 20)
    r = qc.simulate_quarter_car(sov.HEYNS_VEHICLE, inp, fs, (road.n_samples + n_lead) / fs, ("body_acc", "wheel_acc"))
    clean = np.column_stack([r["body_acc"][0, n_lead:], r["wheel_acc"][0, n_lead:]])
    return clean + noise * clean.std(axis=0) * rng.standard_normal(clean.shape), clean.std(axis=0) * noise


def run_arx(seq) -> dict:
    s = ARX_SETUP
    rng = np.random.default_rng(seq)
    fs, v = s["fs_hz"], s["speed_kmh"] / 3.6
    gd = class_mean(s["road_class"])
    grid = dict(na_values=range(s["grid"]["na"][0], s["grid"]["na"][1] + 1),
                nb_values=range(s["grid"]["nb"][0], s["grid"]["nb"][1] + 1), nk_values=tuple(s["grid"]["nk"]))
    ident = road_time_history(gd, v, s["identification_s"], fs, rng)
    meas, sig = _measure(ident, rng, s["noise_fraction"])
    u = ident.elevation()
    t = time.perf_counter()
    fwd = [select_order(meas[:, c], u, 1 / fs, refine=s["refine"], max_pole_radius=1.0, **grid)[0] for c in range(2)]
    sos = butter(2, s["highpass_hz"], "highpass", fs=fs, output="sos")
    inv, _ = rr.fit_inverse_arx(sosfilt(sos, meas, axis=0), sosfilt(sos, u), 1 / fs, refine=s["refine"],
                                max_pole_radius=1.001, **grid)
    inv_plain, _ = rr.fit_inverse_arx(meas, u, 1 / fs, refine=s["refine"], max_pole_radius=1.001, **grid)
    t_ident = time.perf_counter() - t
    inc = rr.iso8608_increment_std(gd, v, fs, band_top_cycles_m=2.83)      # the generated roads' ISO band
    sigma_model = [float(np.sqrt(m.noise_variance)) for m in fwd]
    runs, example = [], None
    for k in range(s["n_validation"]):
        road = road_time_history(gd, v, s["validation_s"], fs, rng)
        y, _ = _measure(road, rng, s["noise_fraction"])
        truth = road.elevation()
        with np.errstate(all="ignore"):
            est_inv = rr.reconstruct_inverse_arx(inv, y)
            est_plain = rr.reconstruct_inverse_arx(inv_plain, y)
        t = time.perf_counter()
        reg = rr.reconstruct_regularised(fwd, y, sigma_model, inc)
        t_reg = time.perf_counter() - t
        reg_body = rr.reconstruct_regularised(fwd[:1], y[:, :1], sigma_model[:1], inc)
        corr = lambda e: ({"raw": rr.correlation(truth, e), "above_hp": rr.correlation(truth, e, fs, s["highpass_hz"], trim_s=2.0)}  # noqa: E731
                          if np.all(np.isfinite(e)) else {"raw": float("nan"), "above_hp": float("nan")})
        runs.append({"forward_fit_percent": [fit_percent(y[:, c], fwd[c].simulate(truth)) for c in range(2)],
                     "inverse_arx": corr(est_inv), "inverse_arx_no_prefilter": corr(est_plain),
                     "regularised": corr(reg.road_m), "regularised_body_only": corr(reg_body.road_m),
                     "regularised_status": reg.status, "regularised_time_s": t_reg})
        if k == 0:
            example = {"t": np.arange(truth.size) / fs, "truth": truth, "inverse": est_inv, "regularised": reg.road_m}

    def summary(key, sub):
        vals = np.array([r[key][sub] for r in runs])
        return {"mean": float(np.mean(vals)), "min": float(np.min(vals)), "max": float(np.max(vals))}

    return {"setup": s, "identification_time_s": t_ident, "increment_std_m": inc, "sensor_noise_rms": sig.tolist(),
            "forward_orders": [{"channel": ch, "na": m.na, "nb": m.nb[0], "nk": m.nk[0], "output_error_rms": e}
                               for ch, m, e in zip(("body_acc", "axle_acc"), fwd, sigma_model)],
            "inverse_orders": {"na": inv.na, "nb": list(inv.nb), "nk": list(inv.nk),
                               "pole_radius": float(np.max(np.abs(inv.poles())))},
            "inverse_plain_orders": {"na": inv_plain.na, "nb": list(inv_plain.nb), "nk": list(inv_plain.nk)},
            "runs": runs,
            "summary": {k: {sub: summary(k, sub) for sub in ("raw", "above_hp")}
                        for k in ("inverse_arx", "inverse_arx_no_prefilter", "regularised", "regularised_body_only")},
            "forward_fit_percent_mean": np.mean([r["forward_fit_percent"] for r in runs], axis=0).tolist(),
            "_example": example}


def figure_arx(d, path):
    ex = d["_example"]
    k = (ex["t"] >= 20) & (ex["t"] < 30)
    fig, axes = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    hp = lambda x: rr.highpass(x, d["setup"]["fs_hz"], d["setup"]["highpass_hz"])  # noqa: E731
    for ax, f, title in ((axes[0], lambda x: x - np.mean(x[k]), "as reconstructed (mean of the window removed)"),
                         (axes[1], hp, f"both high-passed at {d['setup']['highpass_hz']} Hz")):
        ax.plot(ex["t"][k], 1e3 * f(ex["truth"])[k], "k", lw=1.5, label="true road")
        if np.all(np.isfinite(ex["inverse"])):
            ax.plot(ex["t"][k], 1e3 * f(ex["inverse"])[k], "C0", lw=1, label="inverse ARX")
        ax.plot(ex["t"][k], 1e3 * f(ex["regularised"])[k], "C3", lw=1, label="regularised (cvxpy)")
        span = np.ptp(1e3 * f(ex["truth"])[k])
        ax.set_ylim(-1.5 * span, 1.5 * span)          # the inverse ARX's drift leaves the frame: it is the point
        ax.set_ylabel("road elevation [mm]"); ax.set_title(title); ax.grid(alpha=0.3); ax.legend(fontsize=8)
    axes[1].set_xlabel("time [s]")
    fig.suptitle("000: road reconstructed from noisy body and axle accelerations (SYNTHETIC, validation road 1)")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------------------------------------ report
def _f(x, n=3):
    return "nan" if x is None or not np.isfinite(x) else f"{x:.{n}g}"


def _agree(ours, seed, step):
    return "same grid point" if abs(ours - seed) <= 0.5 * step + 1e-12 else f"differs by {ours - seed:+.3g}"


def markdown(doc) -> str:
    d3, d4, d0, da = doc["003"], doc["004"], doc["000"], doc["arx"]
    L = ["# Vehicle damper workflows of 000, 003 and 004", "",
         f"Produced by `benchmarks/vehicle_workflows.py` (seed {doc['seed']}, {doc['jobs']} jobs, "
         f"{doc['time_s']['total']:.0f} s on {doc['machine']['cpus']} CPUs, {doc['machine']['python']}). "
         "Nothing is tuned to a seed's number; every road, speed and setting is fixed in the script's header. "
         "000's ARX study uses SYNTHETIC measurements made by our own models.", ""]
    pas, cub = d3["schemes"]["passive"], d3["schemes"]["cubic"]
    sw = d0["sweep"]
    real = d0["realisations"]
    best_k = d4["best"]
    arx_reg, arx_inv = da["summary"]["regularised"], da["summary"]["inverse_arx"]
    L += ["## Headline figures beside the seeds'", "",
          "| workflow | quantity | ours | seed | note |", "|---|---|---:|---:|---|",
          f"| 003 quarter car | best passive damping ratio zeta (grid 0.1) | {pas['best']:g} (local search {d3['solved']['zeta']['runs']['local']['x']:.3f}, GA {d3['solved']['zeta']['runs']['ga']['x']:.3f}) | ~0.3 (from its Tables 2-3: {pas['seed_best']:g}) | {_agree(pas['best'], 0.3, 0.1)} |",
          f"| 003 quarter car | best cubic coefficient B [s^2/m^2] (grid 0.1) | {cub['best']:g} (local {d3['solved']['B_cubic']['runs']['local']['x']:.3f}, GA {d3['solved']['B_cubic']['runs']['ga']['x']:.3f}) | ~0.7 (Tables 10-11: {cub['seed_best']:g}) | {_agree(cub['best'], 0.7, 0.1)}; the index is flat: B 0.5-1.0 within {100 * (max(np.array(cub['J_m'])[5:11]) / cub['J_min_m'] - 1):.1f} % |",
          f"| 003 quarter car | PI of the best cubic damper (J_cr / best passive J_cr) | {cub['PI_min']:.3f} | {cub['seed_PI_min']:.3f} (Tables) | both: cubic beats the best linear damper |",
          f"| 003 check | RMS under white road velocity vs Lyapunov (zeta 0.3) | body acc {d3['lyapunov']['deviation_percent']['body_acc']:+.2f} %, workspace {d3['lyapunov']['deviation_percent']['workspace']:+.2f} %, tyre load {d3['lyapunov']['deviation_percent']['tyre_force']:+.2f} % | within 2 % (issue) | sampling error of 8 x 95 s |",
          f"| 000 seat on vehicle | best damper magnification factor, road 2 (sweep; solver) | {sw['best_factor'][1]:g}; {d0['solver']['x']:.2f} | 1.6 | {_agree(sw['best_factor'][1], 1.6, 0.2)}, but see the next row |",
          f"| 000 seat on vehicle | best factor on {real['n']} more road-2 realisations (each; of their mean objective) | {', '.join(f'{b:g}' for b in real['best_factor_max_running'])}; {real['best_factor_of_mean_max_running']:g} | 1.6 | the maximum of a 1 s running RMS is one worst second: its optimum moves with the road |",
          f"| 000 seat on vehicle | best factor, road 1 | {sw['best_factor'][0]:g} | (1.6, road 2 only) | |",
          f"| 000 seat on vehicle | max running wRMS at the seat at factor 1, road 2 [m/s^2] | {sw['max_running_wrms_m_s2'][1][4]:.2f} | 3.4-5 (its plot, Road 2) | different vehicle, seat and road: an order-of-magnitude check only |",
          f"| 000 vehicle | reference damping ratio | {(d0['vehicle']['zeta_rebound'] + d0['vehicle']['zeta_compression']) / 2:.3f} | 0.27 | from 000's own numbers |",
          f"| 004 Semar-T | best c_s of 700-1500 N s/m by Wk wRMS (ISO road; 004's 1 Hz sine) | {best_k['c_s_Ns_m_random_road_wrms']:.0f}; {best_k['c_s_Ns_m_sine_wrms']:.0f} | 900 | {'differs: ' if best_k['c_s_Ns_m_random_road_wrms'] != 900 else ''}see the 004 section |",
          f"| 004 Semar-T | best k_s of 15-27 kN/m (ISO road; 1 Hz sine) | {best_k['k_s_N_m_random_road_wrms']:.0f}; {best_k['k_s_N_m_sine_wrms']:.0f} | 15000 | {'same on the random road' if best_k['k_s_N_m_random_road_wrms'] == 15000 else 'differs on the random road'}; the sine sits on the body mode, see the 004 section |",
          f"| 004 Semar-T | full load (1400 kg) vs half load (1200 kg) wRMS [m/s^2] | {d4['load']['full_1400kg_wrms_m_s2']:.3f} vs {d4['load']['half_1200kg_wrms_m_s2']:.3f} | full load better | {'same' if d4['load']['full_1400kg_wrms_m_s2'] < d4['load']['half_1200kg_wrms_m_s2'] else 'differs'} |",
          f"| 000 road reconstruction | correlation true vs reconstructed road, regularised (raw; above {da['setup']['highpass_hz']} Hz) | {arx_reg['raw']['mean']:.2f} ({arx_reg['raw']['min']:.2f}-{arx_reg['raw']['max']:.2f}); {arx_reg['above_hp']['mean']:.3f} | 0.87 | mean (range) over {da['setup']['n_validation']} synthetic validation roads |",
          f"| 000 road reconstruction | same, inverse ARX (raw; above {da['setup']['highpass_hz']} Hz) | {arx_inv['raw']['mean']:.2f} ({arx_inv['raw']['min']:.2f}-{arx_inv['raw']['max']:.2f}); {arx_inv['above_hp']['mean']:.3f} | 0.87 | the inverse model integrates, so it drifts below the body mode |",
          ""]
    # ---- 003
    L += ["## 003: quarter car and damping schemes", "",
          "003's passenger car (m_s 240 kg, m_u 36 kg, k_s 16 kN/m, k_t 160 kN/m, no tyre damping; c_crit = 2 sqrt(k_s m_s) = "
          "3919 N s/m, 003: 3920), 10 s from rest, RMS over 2-10 s, RK4 at 0.5 ms (003: RK4, step not stated), "
          "003's 18-term saw-tooth slab at 80 km/h and multi-sine rough road at 20 km/h. "
          "J = 0.03 s^2 RMS(acc) + RMS(workspace) [m] per road, J_cr = 0.8 J_slab + 0.2 J_rough (003 Eq. 6, 16); "
          "the seed's J_cr is recomputed the same way from its Tables 2-13.", "",
          f"Modes of the reference car (zeta 0.3): " + ", ".join(f"{m['f_hz']:.2f} Hz (zeta {m['zeta']:.2f})" for m in d3["modes"]) + ".", "",
          "| scheme | parameter | best (ours) | best (003's tables) | PI at best (ours) | PI at best (003) | best by jerk index (ours / 003) |",
          "|---|---|---:|---:|---:|---:|---:|"]
    for name, s in d3["schemes"].items():
        L.append(f"| {name} | {s['unit']} | {s['best']:g} | {s['seed_best']:g} | {s['PI_min']:.3f} | {s['seed_PI_min']:.3f} | "
                 f"{s['best_jerk']:g} / {s['seed_best_jerk']:g} |")
    L += ["", "RMS values beside 003's tables (passive damping):", "",
          "| zeta | road | workspace ours / 003 [mm] | body acc ours / 003 [m/s^2] | jerk ours / 003 [m/s^3] |",
          "|---:|---|---:|---:|---:|"]
    for i, z in enumerate(pas["grid"]):
        if z not in (0.1, 0.3, 0.5, 1.0, 1.5):
            continue
        for road in ("slab", "rough"):
            o = pas[road]; sd = pas["seed_" + road][i]
            L.append(f"| {z:g} | {road} | {1e3 * o['workspace_rms'][i]:.3f} / {1e3 * sd[0]:.3f} | {o['acc_rms'][i]:.3f} / {sd[1]:.3f} | "
                     f"{o['jerk_rms'][i]:.1f} / {sd[2]:.1f} |")
    dev = {road: np.array([[pas[road]["workspace_rms"][i] / pas["seed_" + road][i][0] - 1,
                            pas[road]["acc_rms"][i] / pas["seed_" + road][i][1] - 1,
                            pas[road]["jerk_rms"][i] / pas["seed_" + road][i][2] - 1] for i in range(1, len(pas["grid"]))])
           for road in ("slab", "rough")}
    L += ["", f"Over zeta 0.1-1.9 our workspace and acceleration RMS are within "
          f"{100 * max(np.abs(dev['slab'][:, :2]).max(), np.abs(dev['rough'][:, :2]).max()):.1f} % of 003's tables; "
          f"the jerk differs by up to {100 * max(np.abs(dev['slab'][:, 2]).max(), np.abs(dev['rough'][:, 2]).max()):.0f} %, "
          "because 003 differentiates its RK4 stage-averaged acceleration backwards over its (unstated) step, we by "
          "central differences at 1 kHz of the exact-stage output; the jerk index is therefore the least comparable number.",
          "Notes, one per difference: the position-dependent scheme b|z| is our reading of 003's illegible Eq. 18, and "
          "its RMS values land near 003's Tables 8-9, which supports the reading; the displacement-switched scheme has a "
          "force jump at z = 0, where fixed-step RK4 is only first-order (1-2 % RMS, measured in tests/test_quarter_car.py); "
          "003's skyhook tables scatter from one zeta to the next (e.g. Table 12 at 0.5 vs 0.6), ours are smooth, "
          "so their best points differ; with zeta = 0 (no damping) the 10 s RMS depends on the start transient in both.", "",
          f"Solvers on the same problems (`tuner.problems.vehicle`): zeta in {d3['solved']['zeta']['bounds']} from "
          f"{d3['solved']['zeta']['runs']['local']['x0']:g}: local search {d3['solved']['zeta']['runs']['local']['x']:.3f} "
          f"({d3['solved']['zeta']['runs']['local']['n_evaluations']} evaluations), GA {d3['solved']['zeta']['runs']['ga']['x']:.3f} "
          f"({d3['solved']['zeta']['runs']['ga']['n_evaluations']}); B in {d3['solved']['B_cubic']['bounds']} from "
          f"{d3['solved']['B_cubic']['runs']['local']['x0']:g}: local {d3['solved']['B_cubic']['runs']['local']['x']:.3f}, "
          f"GA {d3['solved']['B_cubic']['runs']['ga']['x']:.3f}.", "",
          "![003 performance index](vehicle_003_index.png)", ""]
    # ---- 004
    rows = d4["variations"]
    L += ["## 004: Semar-T full vehicle (7 DOF)", "",
          "Table 3.1 data (1400 kg, I_yy 1263.5, I_xx 450.1 kg m^2, unsprung 40/35 kg, tyres 200 kN/m, l_f = l_r = 0.95 m, "
          "half track 0.65 m), k_s and c_s per corner. Undamped natural frequencies (eig of M^-1 K): "
          + ", ".join(f"{f:.3f}" for f in d4["undamped_hz"]) + " Hz. I_yy = m l_f l_r exactly (dynamic index 1), so heave "
          "and pitch decouple at the same frequency (their mode shapes are then any mix of the two).", "",
          "| mode | f [Hz] | zeta [-] |", "|---|---:|---:|"]
    L += [f"| {m['dof']} | {m['f_hz']:.3f} | {m['zeta']:.3f} |" for m in d4["modes"]]
    L += ["", f"ISO 2631-1 evaluation: Wk-weighted RMS of the heave acceleration at the CG, steady state over an ISO 8608 "
          f"class {d4['road']['class']} road at {d4['road']['speed_kmh']:g} km/h ({d4['road']['tracks']}, "
          f"{d4['road']['duration_s']:g} s), and over 004's sinusoid ({1e3 * d4['sine']['amplitude_m']:g} mm, "
          f"{d4['sine']['frequency_hz']:g} Hz, both tracks, wheelbase delay at {d4['sine']['speed_kmh']:g} km/h). "
          "Bump: cosine 50 mm x 0.5 m under both tracks; cleat: 20 mm x 0.1 m under the left track, both at 20 km/h.", "",
          "| var. | k_s [kN/m] | c_s [N s/m] | wRMS road [m/s^2] | ISO 2631 reaction | pitch acc RMS [rad/s^2] | FL travel RMS [mm] | sine wRMS [m/s^2] | bump peak heave acc [m/s^2] | cleat peak roll acc [rad/s^2] |",
          "|---|---:|---:|---:|---|---:|---:|---:|---:|---:|"]
    for label, r in rows.items():
        rr_ = r["random_road"]
        L.append(f"| {label} | {r['k_s_N_m'] / 1e3:g} | {r['c_s_Ns_m']:g} | {rr_['wrms_m_s2']:.3f} | {rr_['reaction']} | "
                 f"{rr_['pitch_acc_rms_rad_s2']:.3f} | {1e3 * rr_['susp_FL_rms_m']:.1f} | {r['sine']['heave_wrms_m_s2']:.3f} | "
                 f"{r['bump']['peak_heave_acc_m_s2']:.2f} | {r['cleat_left']['peak_roll_acc_rad_s2']:.2f} |")
    c_best, k_best = best_k["c_s_Ns_m_random_road_wrms"], best_k["k_s_N_m_random_road_wrms"]
    wr1 = [rows[k]["random_road"]["wrms_m_s2"] for k in ("1a", "1b", "1c", "1d", "1e")]
    wr2 = [rows[k]["random_road"]["wrms_m_s2"] for k in ("2a", "2b", "2c", "2d", "2e")]
    c_sine, k_sine = best_k["c_s_Ns_m_sine_wrms"], best_k["k_s_N_m_sine_wrms"]
    mono = lambda w: "rises monotonically" if np.all(np.diff(w) > 0) else ("falls monotonically" if np.all(np.diff(w) < 0) else "is not monotonic")  # noqa: E731
    L += ["", f"Trends on the random road: the weighted RMS {mono(wr1)} with c_s ({wr1[0]:.3f} -> {wr1[-1]:.3f} m/s^2) and "
          f"{mono(wr2)} with k_s ({wr2[0]:.3f} -> {wr2[-1]:.3f} m/s^2), so the best of 004's variations are c_s = {c_best:.0f} "
          f"and k_s = {k_best:.0f}. On 004's 1 Hz sine the best are c_s = {c_sine:.0f} and k_s = {k_sine:.0f}: that input sits "
          f"on the body modes ({d4['undamped_hz'][0]:.2f}-{d4['undamped_hz'][2]:.2f} Hz), where more damping and a stiffer "
          "spring (moving the mode away from 1 Hz) both help.",
          f"004 concludes c_s = 900 and k_s = 15000 from Bode plots, time responses and the ISO 2631:1985 boundary chart, "
          "judged by eye between curves that cross; we rank by one number, the ISO 2631-1:1997 Wk-weighted RMS. "
          + ("Our random-road ranking agrees on k_s and not on c_s: at 0.14-0.3 of critical, more damping adds more "
             "acceleration above the body mode (4-8 Hz, where Wk peaks) than it removes at it, so no interior optimum "
             "appears on a random road; 900 is never best by a single comfort number in our runs."
             if (k_best == 15000 and c_best != 900) else "See the table for where our ranking and 004's agree."),
          f"Full vs half load: {d4['load']['full_1400kg_wrms_m_s2']:.3f} vs {d4['load']['half_1200kg_wrms_m_s2']:.3f} m/s^2 "
          "(inertias kept at Table 3.1's values for the half load: 004 gives none).", "",
          "![004 frequency responses](vehicle_004_frf.png)", "", "![004 comfort map](vehicle_004_comfort.png)", ""]
    # ---- 000
    v = d0["vehicle"]
    L += ["## 000: the 001 seat on 000's vehicle, damper magnification sweep", "",
          f"Vehicle corner from 000's slides: m_s = 13300/4 = {v['m_s']:.0f} kg, k_s = {v['k_s'] / 1e3:.0f} kN/m, average "
          f"damping 18.5 kN s/m (zeta {(v['zeta_rebound'] + v['zeta_compression']) / 2:.3f}) split rebound/compression 2.33 "
          f"(zeta {v['zeta_rebound']:.3f} / {v['zeta_compression']:.3f}), tyre {v['k_t'] / 1e6:.1f} MN/m with 10 % damping "
          f"({v['c_t']:.0f} N s/m); unsprung mass {v['m_u']:.0f} kg is our estimate (000 gives none). Modes at the mean "
          "damping: " + ", ".join(f"{m['f_hz']:.2f} Hz (zeta {m['zeta']:.2f})" for m in d0["vehicle_modes_mean_damping"])
          + f". The 001 seat (Table 3, 65 kg) sits on the body; ISO 8608 roads, {d0['duration_s']:g} s at {d0['fs_hz']:g} Hz "
          "(000: 120 s), 8 s lead-in discarded. Objective: maximum of the 1 s running Wk-weighted RMS at the seat.", "",
          "| factor | " + " | ".join(f"{r['name']} (class {r['class']}, {r['speed_kmh']:g} km/h): max running wRMS / seat wRMS / floor wRMS [m/s^2], travel std [mm]" for r in d0["roads"]) + " | 001 truck instead, road 2 max running wRMS |",
          "|---:|" + "---|" * (len(d0["roads"]) + 1)]
    for i, fct in enumerate(sw["factors"]):
        cells = [f"{sw['max_running_wrms_m_s2'][k][i]:.3f} / {sw['seat_wrms_m_s2'][k][i]:.3f} / {sw['floor_wrms_m_s2'][k][i]:.3f}, "
                 f"{1e3 * sw['travel_std_m'][k][i]:.2f}" for k in range(len(d0["roads"]))]
        L.append(f"| {fct:g} | " + " | ".join(cells) + f" | {d0['truck']['max_running_wrms_m_s2'][1][i]:.3f} |")
    obj2 = np.array(sw["max_running_wrms_m_s2"][1])
    f16 = obj2[sw["factors"].index(1.6)] if 1.6 in sw["factors"] else np.nan
    L += ["", f"Best factor: {', '.join(f'{r}: {b:g}' for r, b in zip((x['name'] for x in d0['roads']), sw['best_factor']))} "
          f"(000: 1.6); the local solver on road 2 from {d0['solver']['x0']:g} ends at {d0['solver']['x']:.3f} "
          f"({d0['solver']['f_m_s2']:.3f} m/s^2, {d0['solver']['n_evaluations']} evaluations). With 001's truck instead the best "
          f"factors are {', '.join(f'{b:g}' for b in d0['truck']['best_factor'])}.",
          f"On road 2 the objective at 1.6 is {100 * (f16 / obj2.min() - 1):.1f} % above our optimum; the bowl is shallow "
          f"(factor 1.0 to 2.0 within {100 * (max(obj2[4:10]) / obj2.min() - 1):.0f} %). Over {real['n']} more road-2 "
          f"realisations the best factor by the maximum running wRMS is {', '.join(f'{b:g}' for b in real['best_factor_max_running'])} "
          f"(of the mean objective: {real['best_factor_of_mean_max_running']:g}); by the whole-record seat wRMS it is "
          f"{', '.join(f'{b:g}' for b in real['best_factor_seat_wrms'])} (of the mean: {real['best_factor_of_mean_seat_wrms']:g}). "
          "The maximum of a 1 s running RMS is decided by the worst second of each road, so its optimum moves from road to "
          "road; a match with 000's 1.6 on one road is therefore no evidence by itself. 000's vehicle had a measured "
          "nonlinear damper, all four corners and a reconstructed track profile, none of which we have.",
          f"Speed: the 12 factors x {len(d0['roads'])} roads run as one batched vehicle call plus "
          f"{12 * len(d0['roads'])} seat simulations; serial {d0['timing']['sweep_serial_s']:.2f} s, "
          f"{doc['jobs']} jobs {d0['timing']['sweep_%d_jobs_s' % doc['jobs']]:.2f} s (000: 55 runs of 120 s in 15 h); "
          f"results identical: {d0['serial_equals_parallel']}"
          + ("; the job is too small for a second worker to pay on this shared machine." if
             d0['timing']['sweep_%d_jobs_s' % doc['jobs']] >= d0['timing']['sweep_serial_s'] else "."), "",
          "![000 sweep](vehicle_000_sweep.png)", ""]
    # ---- ARX
    s = da["setup"]
    L += ["## 000: ARX identification and road reconstruction (SYNTHETIC data)", "",
          f"Measurements: body and axle acceleration of the 000 vehicle corner above (asymmetric damper, so not an ARX "
          f"system) at {s['fs_hz']:g} Hz with {100 * s['noise_fraction']:g} % white sensor noise, on ISO 8608 class "
          f"{s['road_class']} roads at {s['speed_kmh']:g} km/h; one {s['identification_s']:g} s identification road, "
          f"{s['n_validation']} independent {s['validation_s']:g} s validation roads. Orders by AIC over na, nb in "
          f"{s['grid']['na']}, nk in {s['grid']['nk']}, each fit refined by {s['refine']} Steiglitz-McBride iterations "
          "(plain ARX at 200 Hz fits the equation error, dominated by high frequencies where the road has no power, and "
          "simulated badly: see tuner/analysis/arx.py).", "",
          "| model | orders (na, nb, nk) | check on validation roads |", "|---|---|---|"]
    for fo, fit in zip(da["forward_orders"], da["forward_fit_percent_mean"]):
        L.append(f"| forward road -> {fo['channel']} | ({fo['na']}, {fo['nb']}, {fo['nk']}) | simulation fit {fit:.1f} % "
                 f"(output-error RMS {fo['output_error_rms']:.3g} m/s^2) |")
    io = da["inverse_orders"]
    L.append(f"| inverse (body, axle acc) -> road, fitted high-passed at {s['highpass_hz']} Hz | ({io['na']}, {io['nb']}, {io['nk']}) | "
             f"largest pole {io['pole_radius']:.4f} (integrators) |")
    ip = da["inverse_plain_orders"]
    L.append(f"| inverse, no prefilter | ({ip['na']}, {ip['nb']}, {ip['nk']}) | |")
    L += ["", "| reconstruction | correlation, raw: mean (min-max) | correlation above "
          f"{s['highpass_hz']} Hz: mean (min-max) |", "|---|---:|---:|"]
    names = {"inverse_arx": "inverse ARX (prefiltered fit)", "inverse_arx_no_prefilter": "inverse ARX (no prefilter)",
             "regularised": "regularised, cvxpy, body + axle", "regularised_body_only": "regularised, cvxpy, body only"}
    for key, label in names.items():
        sm = da["summary"][key]
        L.append(f"| {label} | {_f(sm['raw']['mean'])} ({_f(sm['raw']['min'])}-{_f(sm['raw']['max'])}) | "
                 f"{_f(sm['above_hp']['mean'])} ({_f(sm['above_hp']['min'])}-{_f(sm['above_hp']['max'])}) |")
    t_reg = np.mean([r["regularised_time_s"] for r in da["runs"]])
    L += ["", f"Regularised reconstruction: minimise the noise-weighted misfit to both channels through the forward ARX "
          f"models (weights: their output-error RMS) plus the ISO 8608 prior on road increments (RMS {1e3 * da['increment_std_m']:.3f} mm "
          f"per sample, the MAP estimate for a waviness-2 road), sum(u) = 0; {12000 * 3:d} unknowns, Clarabel "
          f"{t_reg:.1f} s per road.",
          "000 reports 0.87 for its reconstructed road. Ours: the accelerations carry the road above the body mode "
          f"almost completely (correlation {da['summary']['regularised']['above_hp']['mean']:.3f} above {s['highpass_hz']} Hz), "
          "but an ISO road's elevation variance sits mostly at the longest wavelengths, which an accelerometer sees as "
          "omega^2 u, so the raw correlation is decided by the slowest few waves of each road and scatters from road to "
          "road (the range above); the inverse ARX, an integrator, drifts there as 000 saw ('a slight shift in mean').", "",
          "![000 road reconstruction](vehicle_000_road.png)", ""]
    L += ["## Runtime", "", "| part | time [s] |", "|---|---:|"] + [f"| {k} | {v:.1f} |" for k, v in doc["time_s"].items()]
    return "\n".join(L) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=SEED)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=Path, default=ROOT / "results")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    seqs = dict(zip(("003", "004", "000", "arx"), np.random.SeedSequence(args.seed).spawn(4)))
    backend = make_backend(args.jobs)
    times, doc = {}, {}
    t0 = time.perf_counter()
    for key, run in (("003", lambda: run_003(seqs["003"], backend)), ("004", lambda: run_004(seqs["004"])),
                     ("000", lambda: run_000(seqs["000"], args.jobs)), ("arx", lambda: run_arx(seqs["arx"]))):
        t = time.perf_counter()
        doc[key] = run()
        times[key] = time.perf_counter() - t
        log(f"{key}: {times[key]:.1f} s")
    t = time.perf_counter()
    figure_003(doc["003"], args.out / "vehicle_003_index.png")
    figure_004(doc["004"], args.out / "vehicle_004_frf.png", args.out / "vehicle_004_comfort.png")
    figure_000(doc["000"], args.out / "vehicle_000_sweep.png")
    figure_arx(doc["arx"], args.out / "vehicle_000_road.png")
    times["figures"] = time.perf_counter() - t
    times["total"] = time.perf_counter() - t0
    doc.update({"seed": args.seed, "jobs": args.jobs, "time_s": times, "seed_headlines": SEED_HEADLINES,
                "machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform()},
                "synthetic_data": "000's ARX study uses measurements simulated by tuner's own models"})
    doc["arx"].pop("_example")
    atomic_write_text(args.out / "vehicle.md", markdown(doc))
    atomic_write_text(args.out / "vehicle.json", json.dumps(doc, indent=2, default=float, allow_nan=True) + "\n")
    log(f"wrote {args.out / 'vehicle.md'} and .json; total {times['total']:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
