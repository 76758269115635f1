#!/usr/bin/env python3
"""The MAE floor of the Table 22 run (docs/results/tables_18_22_nmpc.md, "Issue 28").

From the cA = 0.1 steady state (Tj = 218.7777 K), the input that raises cA fastest under
|dTj| <= 10 K per 0.5 s sample and Tj >= 164 K is taken to be bang-bang: Tj falls by 10 K a sample
to 164 K and stays there. Its cA(k) summed as |0.4 - cA(k)| until cA first reaches 0.4 (and 0
after) is the smallest error sum an admissible input can have if no input raises cA faster
(checked against the true-model NMPC run when given: its cA must never exceed this one's before
0.4). Prints the floor of the MAE over 100 s and 200 s as cicada's metric counts it: samples
k = 1..N, the sample at t0 excluded (docs/experiments.md), N = 200 and 400.

    scripts/cstr_mae_bound.py [runs/nmpc_cstr_true/timeseries.csv]
Pure Python (RK4, 200 steps per sample), the parameters of Table 19 (docs/cstr.md).
"""
import csv
import math
import sys

Q, BETA, GAMMA = 20.0 / 100.0, 596619.0 / (1000.0 * 4.2), 20000.0 / (100.0 * 1000.0 * 4.2)
K0, E_R, T_IN, CA_IN = 6.85e11, 76543.704 / 8.314, 275.0, 1.0
TS, STEPS = 0.5, 200


def f(ca, t, tj):
    r = 2.0 * K0 * math.exp(-E_R / t) * ca * ca
    return Q * (CA_IN - ca) - r, Q * (T_IN - t) + BETA * r - GAMMA * (t - tj)


def sample(ca, t, tj):
    h = TS / STEPS
    for _ in range(STEPS):
        a = f(ca, t, tj)
        b = f(ca + h / 2 * a[0], t + h / 2 * a[1], tj)
        c = f(ca + h / 2 * b[0], t + h / 2 * b[1], tj)
        d = f(ca + h * c[0], t + h * c[1], tj)
        ca += h / 6 * (a[0] + 2 * b[0] + 2 * c[0] + d[0])
        t += h / 6 * (a[1] + 2 * b[1] + 2 * c[1] + d[1])
    return ca, t


def main():
    ca, t, tj = 0.1, 367.449002, 218.777709
    rise, errors = [ca], [abs(0.4 - ca)]
    k = 0
    while ca < 0.4 and k < 400:
        tj = max(164.0, tj - 10.0)  # u(k) applied over [k Ts, (k + 1) Ts)
        ca, t = sample(ca, t, tj)
        k += 1
        rise.append(ca)
        errors.append(max(0.0, 0.4 - ca))
    print(f"bang-bang: cA reaches 0.4 at sample {k} (t = {k * TS:.1f} s); Tj = 164 K from sample 6")
    for n, label in ((200, "100 s"), (400, "200 s")):
        print(f"MAE floor over {label} (k = 1..{n}): {sum(errors[1:n + 1]) / n:.5f}")
    if len(sys.argv) > 1:
        with open(sys.argv[1]) as fh:
            rows = list(csv.DictReader(fh))
        col = next(c for c in rows[0] if c.startswith("plant.cA"))
        worst = max(float(r[col]) - rise[i] for i, r in enumerate(rows[: len(rise) - 1]))
        print(f"{sys.argv[1]}: max over the rise of cA(run) - cA(bang-bang) = {worst:.3g} (<= 1e-6: it rises no faster than the bang-bang input; the two integrators differ by ~1e-9)")


if __name__ == "__main__":
    main()
