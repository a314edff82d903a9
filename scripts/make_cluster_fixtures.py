#!/usr/bin/env python3
"""Make the spectral-clustering fixtures: non-convex point sets and scikit-learn's
SpectralClustering labels for them, with a fixed kernel width and k.

    pip install scikit-learn
    python3 scripts/make_cluster_fixtures.py fixtures/clustering

Each JSON file: {"name", "dim", "points": [[...], ...], "gamma", "n_clusters",
"sklearn_labels": [...], "sklearn_version"}. gamma is scikit-learn's rbf parameter,
K = exp(-gamma |x - y|^2), i.e. sigma = sqrt(1 / (2 gamma)).
"""
import json
import pathlib
import sys

import numpy as np
import sklearn
from sklearn.cluster import SpectralClustering
from sklearn.datasets import make_blobs, make_circles, make_moons

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "fixtures/clustering")
out.mkdir(parents=True, exist_ok=True)

cases = []
x, _ = make_moons(n_samples=300, noise=0.05, random_state=0)
cases.append(("two_moons", x, 30.0, 2))
x, _ = make_circles(n_samples=300, factor=0.5, noise=0.04, random_state=1)
cases.append(("circles", x, 40.0, 2))
x, _ = make_blobs(n_samples=300, centers=3, random_state=170)
x = x @ np.array([[0.6, -0.6], [-0.4, 0.8]])
# At gamma = 2 the blobs blur into each other (scikit-learn itself recovers the generating
# partition only at ARI 0.81 there); at 5 the partition is well defined.
cases.append(("anisotropic_blobs", x, 5.0, 3))

for name, x, gamma, k in cases:
    model = SpectralClustering(n_clusters=k, affinity="rbf", gamma=gamma, assign_labels="kmeans", random_state=0)
    labels = model.fit_predict(x)
    (out / f"{name}.json").write_text(
        json.dumps(
            {
                "name": name,
                "dim": int(x.shape[1]),
                "points": [[round(float(v), 12) for v in row] for row in x],
                "gamma": gamma,
                "n_clusters": k,
                "sklearn_labels": [int(v) for v in labels],
                "sklearn_version": sklearn.__version__,
            }
        )
    )
    print(name, np.bincount(labels))
