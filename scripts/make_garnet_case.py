#!/usr/bin/env python3
"""Writes a `mice prove` case on a Garnet model of any size, for timing `--certify`.

    mice cmdp generate garnet -S 50 -A 4 --seed 3 -o DIR/g.model.json
    python3 scripts/make_garnet_case.py DIR/g.model.json CHECK VARIANT DIR/case.json
    mice prove --replay DIR/case.json --rewrite      # fills in the verdict and slack
    mice prove --certify DIR/case.json

pi is random (each row uniform draws + 0.05, normalized), pi' = 0.9 pi + 0.1 (another
random policy), c^I ~ U[0, 0.3), h = 0.6, delta = 0.01, t = 20; the seed is fixed (5).
`--raise-threshold X` adds X to the model's threshold (a copy is written beside it), so
that problem 9 has feasible updates. The recorded verdict is a placeholder until the
replay rewrites it.
"""
import argparse
import json
import os
import random


def policy(rng, states, actions):
    rows = []
    for _ in range(states):
        w = [rng.random() + 0.05 for _ in range(actions)]
        total = sum(w)
        rows.append([x / total for x in w])
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model")
    ap.add_argument("check")
    ap.add_argument("variant")
    ap.add_argument("out")
    ap.add_argument("--raise-threshold", type=float, default=0.0)
    a = ap.parse_args()
    with open(a.model) as f:
        model = json.load(f)
    states, actions = model["states"], model["actions"]
    out_dir = os.path.dirname(os.path.abspath(a.out))
    stem = os.path.splitext(os.path.basename(a.out))[0]
    model_name = os.path.basename(a.model)
    if a.raise_threshold:
        model["threshold"] += a.raise_threshold
        model_name = stem + ".model.json"
        with open(os.path.join(out_dir, model_name), "w") as f:
            json.dump(model, f)
    rng = random.Random(5)
    pi = policy(rng, states, actions)
    other = policy(rng, states, actions)
    nxt = [[0.9 * p + 0.1 * q for p, q in zip(r, s)] for r, s in zip(pi, other)]
    for suffix, p in ((".pi.json", pi), (".pi_next.json", nxt)):
        with open(os.path.join(out_dir, stem + suffix), "w") as f:
            json.dump({"format": "mice-policy", "version": 1, "states": states,
                       "actions": actions, "probabilities": p}, f)
    intrinsic = [[rng.random() * 0.3 for _ in range(actions)] for _ in range(states)]
    case = {"format": "mice-proof-instance", "version": 1, "id": "garnet:" + stem,
            "model": model_name, "pi": stem + ".pi.json", "pi_next": stem + ".pi_next.json",
            "intrinsic": intrinsic, "h": 0.6, "delta": 0.01, "horizon": 20,
            "check": a.check, "variant": a.variant,
            "verdict": "holds", "lhs": 0.0, "rhs": 0.0, "slack": 0.0, "tolerance": 0.0}
    with open(a.out, "w") as f:
        json.dump(case, f)


if __name__ == "__main__":
    main()
