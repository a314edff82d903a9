#!/usr/bin/env python3
"""A numpy model of the monitor's novelty test, for trying other metrics offline.

It reads the observations the evaluation trained and tested on, as the `signature_dump`
example writes them:

    for s in 2018 9071; do for t in grasp unscrew peg; do
      cargo run --release -q -p manigraph-sim --example signature_dump -- $t $s dumps/$s-$t.json
    done; done
    python3 scripts/monitor_model.py global dumps/*-peg.json

and scores them the way `manigraph evaluate` does (every class with at least 5 test
executions recognised at >= 0.9, false alarms at most 10 %, each held-out failure class
found novel in >= 80 % of its executions), with the monitor replaced by this model.

The model (variant `global`) is the Rust monitor of an earlier state without its contact
modes (variant `own_between+stop` is the monitor as it is now): signatures
standardised over all training signatures (spread floored at 0.1), the nearest training
signature after the same skill gives the label, and a signature is novel when that
distance exceeds the skill's novelty distance (`manipulation::novelty_distances`: the
pooled distance, the skill's spread, its successes' spread, a floor at a tenth of the
kernel width). It leaves out the unseen-mode test and labels by the nearest signature's own
outcome instead of its (skill, mode) state's majority. Other variants change one thing:

    skill      standardise each skill's signatures over that skill's training signatures
    within     scale by the pooled within-class spread (class: skill and outcome)
    successes  the pooled distance from the successes' nearest-neighbour distances only
    class      the novelty distance of the nearest signature's class, not of its skill
    quantile   each skill's novelty distance the one `false_alarm` of its own training
               signatures' nearest-neighbour distances exceed, nothing pooled
    reach      as global, but a signature the global test calls novel is a known failure
               when it lies within half the distance from a training failure of that
               skill to the nearest other one of its class (between two observations
               of one failure lies that failure)
    own        as global, but when the nearest training signature is a success, the
               skill's own-successes distance alone (its successes' median
               nearest-neighbour distance times the factor, at least the floor) instead
               of the skill's novelty distance (`manipulation::success_distances`)
    own_reach  own and reach together (the monitor until the evaluation on 32 seeds)
    own_s=R    as own, the factor calibrated on the successes alone (each distance in
               units of its skill's successes' median) at the rate R (default 0.05)
    own2       as own, and novel too when the second-nearest success of the skill lies
               beyond the own-successes distance (a lone training success decides nothing)
    own_between  as own_reach, but the known failure's region the ball whose diameter
               joins a training failure and its nearest classmate: the monitor's touch
               as it is now (without its modes)
    own_between_mode  as own_between, the classmate taken from the failure's own contact
               mode only (the modes as the evaluation found them; measured and not kept)
    V+unseen   (V own or own_reach) and the monitor's unseen-mode rule: novel also when the
               nearest of all training signatures lies in a contact mode never seen after the
               skill and more than three times nearer (the modes as the evaluation found them)
    V+fclass   (V own or own_reach) beside a training failure, the novelty distance of that
               failure's (skill, outcome) class as in `class` instead of the skill's
    V+stop     (V any variant) and the monitor's stop gate: a label holds only when the arm
               stopped within its (skill, outcome) class's stop range, axis by axis the
               training stops' range widened by half of it, at least 0.5 mm, on each side
               (`manipulation::StopRange`); else novel. Needs dumps with stops
               (`own_between+stop` is the monitor as it is now). The environment's
               MONITOR_STOP_FLOOR_MM sets another least margin (measured and not kept)
    V+stopball (V any variant) the gate as a ball about each of the class's training
               stops, its radius the class's largest gap between neighbouring stops, at
               least 0.5 mm (measured and not kept)
    V+stoptol  (V any variant) the gate as each axis's two-sided normal tolerance
               interval of the class's training stops, mean ± k(n)·sd holding
               MONITOR_TOL_COVER (0.99) of the stops with confidence
               MONITOR_TOL_CONFIDENCE (0.95), k by Howe's approximation, at least
               MONITOR_TOL_FLOOR_MM (0.05 mm); the range gate for a class of fewer than 3
               stops; with MONITOR_TOL_BOTH set, the stop must lie within both the range
               and the interval (measured and not kept)
    V+fmax     (V own, own_reach or own_between) beside a training failure, the larger of
               the skill's novelty distance and that failure's class's (`class`)
               (measured and not kept)
    V+stopsucc=K  (V own, own_reach or own_between; with +stop) a signature whose nearest
               training signature is a success, beyond the success distance but within K
               times it, is a success when the arm stopped within the skill's successes'
               stop range (measured and not kept)
    gauss      a Gaussian per (skill, outcome) class instead of nearest neighbours: the
               class's scatter shrunk towards the pooled within-class covariance with
               the weight of 5 observations, the label the class nearest in Mahalanobis
               distance, novel beyond the distance `false_alarm` of the training
               signatures exceed, each with its class fitted without it
"""
import collections
import json
import math
import os
import sys

import numpy as np

FALSE_ALARM = 0.05
FLOOR = 0.1


def calibrated(scores, false_alarm=FALSE_ALARM):
    """The score `false_alarm` of `scores` exceed (modes::calibrated_threshold)."""
    s = sorted(scores)
    if not s:
        return 1.0
    t = s[min(max(math.ceil((1 - false_alarm) * (len(s) + 1)), 1), len(s)) - 1]
    return t if math.isfinite(t) else max([1.0] + [x for x in s if math.isfinite(x)])


def scaling(X, skills, keys, variant):
    """Per skill, the (mean, scale) its signatures are standardised with."""
    if variant == "skill":
        out = {}
        for s in set(skills):
            g = X[skills == s]
            out[s] = (g.mean(0), np.maximum(g.std(0), FLOOR))
        return out
    mean = X.mean(0)
    if variant == "within":
        ss, dof = np.zeros(X.shape[1]), 0
        for k in set(keys):
            g = X[[kk == k for kk in keys]]
            ss += ((g - g.mean(0)) ** 2).sum(0)
            dof += len(g) - 1
        scale = np.maximum(np.sqrt(ss / max(dof, 1)), FLOOR)
    else:
        scale = np.maximum(X.std(0), FLOOR)
    return {s: (mean, scale) for s in set(skills)}


def learn_gauss(training, prior_weight=5.0):
    """Variant `gauss`: a Gaussian per (skill, outcome) class, Mahalanobis distances."""
    X = np.array([r["values"] for r in training])
    keys = [(r["skill"], r["truth"]) for r in training]
    mean, scale = X.mean(0), np.maximum(X.std(0), FLOOR)
    Z = (X - mean) / scale
    d = Z.shape[1]
    groups = collections.defaultdict(list)
    for i, k in enumerate(keys):
        groups[k].append(i)
    ss, dof = np.zeros((d, d)), 0
    for idx in groups.values():
        g = Z[idx] - Z[idx].mean(0)
        ss += g.T @ g
        dof += len(idx) - 1
    pooled = ss / max(dof, 1) + 0.01 * np.eye(d)

    def fit(rows):
        g = Z[rows]
        c = (g - g.mean(0)).T @ (g - g.mean(0))
        cov = (c + prior_weight * pooled) / (len(rows) - 1 + prior_weight)
        return g.mean(0), np.linalg.cholesky(cov * (1 + 1 / len(rows)))

    fits = {k: fit(idx) for k, idx in groups.items()}

    def nearest(z, skill, fits):
        best = (math.inf, None)
        for k, (m, chol) in fits.items():
            if k[0] == skill:
                y = np.linalg.solve(chol, z - m)
                best = min(best, (float(y @ y), k), key=lambda b: b[0])
        return best

    loo = []
    for i, k in enumerate(keys):
        rest = [j for j in groups[k] if j != i]
        without = {kk: v for kk, v in fits.items() if kk != k}
        if rest:
            without[k] = fit(rest)
        loo.append(nearest(Z[i], k[0], without)[0])
    limit = calibrated(loo)

    def monitor(skill, values, stop=None):  # the stop only counts in V+stop
        dist, k = nearest((np.array(values) - mean) / scale, skill, fits)
        return "novel" if k is None or dist > limit else k[1]

    return monitor


STOP_MARGIN_FLOOR_MM = float(os.environ.get("MONITOR_STOP_FLOOR_MM", "0.5"))
STOP_MARGIN_SHARE = 0.5


TOL_COVER = float(os.environ.get("MONITOR_TOL_COVER", "0.99"))
TOL_CONFIDENCE = float(os.environ.get("MONITOR_TOL_CONFIDENCE", "0.95"))
TOL_FLOOR_MM = float(os.environ.get("MONITOR_TOL_FLOOR_MM", "0.05"))


def normal_quantile(q):
    """The standard normal's quantile (Acklam's rational approximation, |error| < 1.2e-9)."""
    a = [-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
         1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00]
    b = [-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
         6.680131188771972e+01, -1.328068155288572e+01]
    c = [-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
         -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00]
    d = [7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
         3.754408661907416e+00]
    if q < 0.02425:
        t = np.sqrt(-2 * np.log(q))
        return (((((c[0]*t+c[1])*t+c[2])*t+c[3])*t+c[4])*t+c[5]) / ((((d[0]*t+d[1])*t+d[2])*t+d[3])*t+1)
    if q > 1 - 0.02425:
        return -normal_quantile(1 - q)
    t = q - 0.5
    r = t * t
    return (((((a[0]*r+a[1])*r+a[2])*r+a[3])*r+a[4])*r+a[5])*t / (((((b[0]*r+b[1])*r+b[2])*r+b[3])*r+b[4])*r+1)


def tolerance_factor(n):
    """Howe's two-sided normal tolerance factor: mean ± k·sd holds TOL_COVER of the
    population with confidence TOL_CONFIDENCE, from n samples (the χ² quantile by
    Wilson–Hilferty)."""
    nu = n - 1
    z = normal_quantile((1 + TOL_COVER) / 2)
    zc = normal_quantile(1 - TOL_CONFIDENCE)
    chi2 = nu * (1 - 2 / (9 * nu) + zc * np.sqrt(2 / (9 * nu))) ** 3
    return np.sqrt(nu * (1 + 1 / n) * z * z / max(chi2, 1e-12))


def stop_gated(training, monitor, ball=False, tolerance=False):
    """`monitor` with the stop gate (variant `V+stop`, `V+stopball` if `ball`, `V+stoptol`
    if `tolerance`: each axis's tolerance interval, mean ± k(n)·sd, at least
    TOL_FLOOR_MM, the range gate where a class has one stop)."""
    stops = collections.defaultdict(list)
    for r in training:
        if r.get("stop") is not None:
            stops[(r["skill"], r["truth"])].append(np.array(r["stop"]))
    reach = {}
    for k, v in stops.items():
        gaps = [min(np.linalg.norm(a - b) for j, b in enumerate(v) if j != i)
                for i, a in enumerate(v)] if len(v) > 1 else [0.0]
        reach[k] = max(STOP_MARGIN_FLOOR_MM, max(gaps))
    box = {}
    for k, v in stops.items():
        lo, hi = np.min(v, 0), np.max(v, 0)
        margin = np.maximum(STOP_MARGIN_FLOOR_MM, STOP_MARGIN_SHARE * (hi - lo))
        box[k] = (lo - margin, hi + margin)
        if tolerance and len(v) > 2:
            mean, sd = np.mean(v, 0), np.std(v, 0, ddof=1)
            half = np.maximum(TOL_FLOOR_MM, tolerance_factor(len(v)) * sd)
            if os.environ.get("MONITOR_TOL_BOTH"):
                lo, hi = box[k]
                box[k] = (np.maximum(lo, mean - half), np.minimum(hi, mean + half))
            else:
                box[k] = (mean - half, mean + half)

    def gated(skill, values, stop=None):
        label = monitor(skill, values, stop)
        k = (skill, label)
        if label == "novel" or stop is None or k not in stops:
            return label
        if ball:
            nearest = min(np.linalg.norm(np.array(stop) - s) for s in stops[k])
            return label if nearest <= reach[k] else "novel"
        lo, hi = box[k]
        return label if ((lo <= np.array(stop)) & (np.array(stop) <= hi)).all() else "novel"

    return gated


def learn(training, variant):
    """The monitor: a function (skill, values[, stop]) -> label ("novel", "success" or a kind)."""
    if variant.endswith("+stop"):
        return stop_gated(training, learn(training, variant[: -len("+stop")]))
    if variant.endswith("+stoptol"):
        return stop_gated(training, learn(training, variant[: -len("+stoptol")]), tolerance=True)
    if variant.endswith("+stopball"):
        return stop_gated(training, learn(training, variant[: -len("+stopball")]), ball=True)
    if variant == "gauss":
        return learn_gauss(training)
    X = np.array([r["values"] for r in training])
    skills = np.array([r["skill"] for r in training])
    success = np.array([r["truth"] == "success" for r in training])
    keys = [(r["skill"], r["truth"]) for r in training]
    scale = scaling(X, skills, keys, variant)
    Z = np.array([(x - scale[s][0]) / scale[s][1] for x, s in zip(X, skills)])
    D = np.sqrt(((Z[:, None, :] - Z[None, :, :]) ** 2).sum(-1))
    n = len(X)
    bandwidth = np.median(np.sort(D, 1)[:, min(math.ceil(math.sqrt(n)), n - 1)])

    def nearest_other(i, same):
        c = [j for j in range(n) if same(j) and j != i]
        return D[i, c].min() if c else math.inf

    nn = np.array([nearest_other(i, lambda j, i=i: skills[j] == skills[i]) for i in range(n)])
    pooled = calibrated(nn[success] if variant == "successes" else nn)
    median = {}
    for s in set(skills):
        f = nn[(skills == s) & np.isfinite(nn)]
        median[s] = np.median(f) if len(f) else None
    factor = calibrated([d / median[s] if median[s] else math.inf for d, s in zip(nn, skills)])
    if variant.startswith("own_s"):
        rate = float(variant.split("=")[1]) if "=" in variant else FALSE_ALARM
        own_median = {}
        for s in set(skills):
            f = nn[(skills == s) & success & np.isfinite(nn)]
            own_median[s] = np.median(f) if len(f) >= 5 else None
        factor_s = calibrated([d / own_median[s] for d, s, ok in zip(nn, skills, success)
                               if ok and own_median[s]], rate)
    limit, success_limit = {}, {}
    for s in set(skills):
        f = nn[(skills == s) & success & np.isfinite(nn)]
        own = factor * np.median(f) if len(f) >= 5 else 0.0
        spread = factor * median[s] if median[s] else 0.0
        limit[s] = max(spread, own, pooled, 0.1 * bandwidth)
        success_limit[s] = max(own, 0.1 * bandwidth) if len(f) >= 5 else limit[s]
        if variant.startswith("own_s") and len(f) >= 5:
            success_limit[s] = max(factor_s * np.median(f), 0.1 * bandwidth)
        if variant == "quantile":
            limit[s] = max(calibrated(list(nn[skills == s])), 0.1 * bandwidth)
    if variant == "class" or "+fclass" in variant or "+fmax" in variant:
        nnc = np.array([nearest_other(i, lambda j, i=i: keys[j] == keys[i]) for i in range(n)])
        med = {}
        for k in set(keys):
            f = [d for d, kk in zip(nnc, keys) if kk == k and math.isfinite(d)]
            med[k] = np.median(f) if f else None
        factor_c = calibrated([d / med[k] if med[k] else math.inf for d, k in zip(nnc, keys)])
        class_limit = {k: max(factor_c * m if m else 0.0, 0.1 * bandwidth) for k, m in med.items()}

    failure_reach = np.zeros(n)
    pairs = []
    if variant.split("+")[0] in ("own_between", "own_between_mode"):
        same_mode = variant.split("+")[0] == "own_between_mode"
        for i in range(n):
            mates = [j for j in range(n) if keys[j] == keys[i] and j != i
                     and (not same_mode or training[j].get("mode") == training[i].get("mode"))]
            if not success[i] and mates:
                j = mates[int(np.argmin(D[i, mates]))]
                pairs.append((i, (Z[i] + Z[j]) / 2, D[i, j] / 2))
    if variant.split("+")[0] in ("reach", "own_reach"):
        for i in range(n):
            mates = [j for j in range(n) if keys[j] == keys[i] and j != i]
            if not success[i] and mates:
                failure_reach[i] = 0.5 * D[i, mates].min()

    # V+stopsucc=K: each skill's successes' stop range, as the stop gate takes it.
    success_box = {}
    for sk in set(skills):
        st = [r["stop"] for r in training
              if r["skill"] == sk and r["truth"] == "success" and r.get("stop") is not None]
        if st:
            lo, hi = np.min(st, 0), np.max(st, 0)
            margin = np.maximum(STOP_MARGIN_FLOOR_MM, STOP_MARGIN_SHARE * (hi - lo))
            success_box[sk] = (lo - margin, hi + margin)
    stop_success = (float(variant.split("+stopsucc=")[1].split("+")[0])
                    if "+stopsucc=" in variant else None)

    modes = [r.get("mode") for r in training]
    seen_modes = collections.defaultdict(set)
    for r in training:
        seen_modes[r["skill"]].add(r.get("mode"))

    def monitor(skill, values, stop=None):  # the stop only counts in V+stop
        if skill not in limit:
            return "novel"
        z = (np.array(values) - scale[skill][0]) / scale[skill][1]
        c = np.where(skills == skill)[0]
        d = np.sqrt(((Z[c] - z) ** 2).sum(1))
        j = c[d.argmin()]
        reach = class_limit[keys[j]] if variant == "class" else limit[skill]
        if "+fclass" in variant and not success[j]:
            reach = class_limit[keys[j]]
        if variant.startswith("own") and success[j]:
            reach = success_limit[skill]
        if "+fmax" in variant and not success[j]:
            reach = max(reach, class_limit[keys[j]])
        if stop_success and success[j] and stop is not None and skill in success_box \
                and reach < d.min() <= stop_success * reach:
            lo, hi = success_box[skill]
            if ((lo <= np.array(stop)) & (np.array(stop) <= hi)).all():
                return "success"
        if variant == "own2" and success[j]:
            near = sorted(dk for dk, k in zip(d, c) if success[k])
            if len(near) < 2 or near[1] > success_limit[skill]:
                return "novel"
        if d.min() <= reach:
            if "+unseen" in variant:
                everywhere = np.sqrt(((Z - z) ** 2).sum(1))
                k = int(everywhere.argmin())
                if modes[k] not in seen_modes[skill] and everywhere[k] < d.min() / 3:
                    return "novel"
            return training[j]["truth"]
        if variant.split("+")[0] in ("own_between", "own_between_mode"):
            inside = [(np.sqrt(((z - m) ** 2).sum()), i) for i, m, r in pairs
                      if skills[i] == skill and np.sqrt(((z - m) ** 2).sum()) <= r]
            if inside:
                return training[min(inside)[1]]["truth"]
        if variant.split("+")[0] in ("reach", "own_reach"):
            inside = [(dk, k) for dk, k in zip(d, c) if dk <= failure_reach[k]]
            if inside:
                return training[min(inside)[1]]["truth"]
        return "novel"

    return monitor


def call(monitor, r):
    """The monitor's label of dumped row `r`, with its stop where it has one."""
    return monitor(r["skill"], r["values"], r.get("stop"))


def score(path, variant):
    """(overall rate, false alarm rate, held-out class -> (novel, executions), bars missed)."""
    dump = json.load(open(path))
    training, tested, drawn = dump["training"], dump["tested"], dump.get("drawn", [])
    monitor = learn(training, variant)
    right, total = collections.Counter(), collections.Counter()
    for r in tested:
        key = (r["skill"], r["truth"])
        total[key] += 1
        right[key] += call(monitor, r) == r["truth"]
    missed = [f"skill {k[0]} {k[1]} {right[k]}/{total[k]}" for k in sorted(total)
              if total[k] >= 5 and right[k] / total[k] < 0.9]
    ok = [k for k in total if k[1] == "success"]
    false_alarm = 1 - sum(right[k] for k in ok) / max(1, sum(total[k] for k in ok))
    if false_alarm > 0.1:
        missed.append(f"false alarms {false_alarm:.3f}")
    novel = {}
    for kind in sorted({r["truth"] for r in training} - {"success"}):
        runs = [r for r in tested + drawn if r["truth"] == kind]
        if not runs:
            continue
        without = learn([r for r in training if r["truth"] != kind], variant)
        found = sum(call(without, r) == "novel" for r in runs)
        novel[kind] = (found, len(runs))
        if found / len(runs) < 0.8:
            missed.append(f"novel {kind} {found}/{len(runs)}")
    overall = float(np.mean([right[k] / total[k] for k in total]))
    return overall, false_alarm, novel, missed


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    variant = sys.argv[1]
    base = variant.removesuffix("+stopball").removesuffix("+stoptol").removesuffix("+stop")
    if base not in ("global", "skill", "within", "successes", "class", "quantile", "reach",
                       "gauss", "own", "own_reach", "own2", "own_between",
                       "own_between_mode") \
            and base.split("+")[0] not in ("own", "own_reach", "own_between", "own_between_mode") \
            and not base.startswith("own_s"):
        sys.exit(f"unknown variant {variant!r}")
    by_task = collections.defaultdict(list)
    for path in sys.argv[2:]:
        seed, task = os.path.basename(path)[: -len(".json")].rsplit("-", 1)
        by_task[task].append((seed, *score(path, variant)))
    for task, rows in by_task.items():
        found = sum(a for r in rows for a, _ in r[3].values())
        runs = sum(b for r in rows for _, b in r[3].values())
        print(f"{task} [{variant}]: bars met at {sum(not r[4] for r in rows)} of {len(rows)} seeds, "
              f"mean overall {np.mean([r[1] for r in rows]):.3f}, false alarms "
              f"{np.mean([r[2] for r in rows]):.3f}, held-out failures novel {found}/{runs}"
              f" = {found / max(1, runs):.3f}")
        for seed, _, _, _, missed in rows:
            if missed:
                print(f"   {seed}: " + "; ".join(missed))


if __name__ == "__main__":
    main()
