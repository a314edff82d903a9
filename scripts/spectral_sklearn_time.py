#!/usr/bin/env python3
"""Time scikit-learn's SpectralClustering (rbf, gamma = 1/(2·0.5²), k = 3, dense arpack
eigensolver as it chooses) on blob data of the same shape as bench/benches/spectral.rs,
for comparison with `cargo bench -p manigraph-bench --bench spectral`.

    pip install scikit-learn
    python3 scripts/spectral_sklearn_time.py
"""
import time

import numpy as np
from sklearn.cluster import SpectralClustering

rng = np.random.default_rng(170)
for n in (300, 1000, 2000):
    centres = np.array([(0.0, 0.0), (4.0, 0.0), (0.0, 4.0)])[np.arange(n) % 3]
    p = centres + rng.normal(0.0, 0.5, size=(n, 2))
    x = p @ np.array([[0.6, -0.6], [-0.4, 0.8]])
    model = SpectralClustering(n_clusters=3, affinity="rbf", gamma=2.0, random_state=0)
    best = float("inf")
    for _ in range(5):
        t = time.perf_counter()
        model.fit_predict(x)
        best = min(best, time.perf_counter() - t)
    print(f"n = {n}: scikit-learn {best * 1e3:.1f} ms (best of 5)")

# The sparse path: the same 15-nearest-neighbour Gaussian affinity as
# `cargo bench -p manigraph-bench --bench spectral` (group spectral_knn): symmetrised by
# union, self-affinity 1, kernel width 0.5; scikit-learn takes it precomputed, and the time
# includes building it.
from scipy.sparse import identity
from sklearn.neighbors import kneighbors_graph

for n in (1000, 10000):
    centres = np.array([(0.0, 0.0), (4.0, 0.0), (0.0, 4.0)])[np.arange(n) % 3]
    p = centres + rng.normal(0.0, 0.5, size=(n, 2))
    x = p @ np.array([[0.6, -0.6], [-0.4, 0.8]])
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        w = kneighbors_graph(x, 15, mode="distance")
        w.data = np.exp(-(w.data**2) / (2 * 0.5**2))
        w = w.maximum(w.T) + identity(n, format="csr")
        SpectralClustering(n_clusters=3, affinity="precomputed", random_state=0).fit_predict(w)
        best = min(best, time.perf_counter() - t)
    print(f"n = {n}, 15 neighbours: scikit-learn {best * 1e3:.1f} ms (best of 3)")
