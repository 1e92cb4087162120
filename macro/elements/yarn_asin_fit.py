#!/usr/bin/env python3
"""Coefficients of yarn_asin (woven_kernel.hpp) and their check.

P(z) = (asin(sqrt z)/sqrt z - 1)/z = sum_{n>=1} c_n z^(n-1), c_n = C(2n, n) / (4^n (2n + 1)),
interpolated at the 12 Chebyshev nodes of [0, 1/4] in exact rational arithmetic (series summed to
120 terms: truncation below 0.25^120), then rounded to doubles. Prints the coefficients from the
highest degree down (the order of the Horner scheme) and the largest error of the C++ formula
(emulated in Python doubles, no fused multiply-add) against math.asin on [-1, 1].
"""
import math
from fractions import Fraction as F

DEGREE = 11
C = [F(math.comb(2 * n, n), 4**n * (2 * n + 1)) for n in range(1, 121)]


def p_exact(z):
    s, p = F(0), F(1)
    for c in C:
        s += c * p
        p *= z
    return s


def fit():
    m = DEGREE + 1
    nodes = [math.cos(math.pi * (k + 0.5) / m) for k in range(m)]  # t in [-1, 1], z = (1 + t)/8
    rows = [[F(t) ** j for j in range(m)] + [p_exact((1 + F(t)) / 8)] for t in nodes]
    for i in range(m):  # Gauss-Jordan, exact
        piv = max(range(i, m), key=lambda r: abs(rows[r][i]))
        rows[i], rows[piv] = rows[piv], rows[i]
        for r in range(m):
            if r != i:
                f = rows[r][i] / rows[i][i]
                rows[r] = [x - f * y for x, y in zip(rows[r], rows[i])]
    ct = [rows[i][m] / rows[i][i] for i in range(m)]
    cz = [F(0)] * m  # t = 8 z - 1
    for j, c in enumerate(ct):
        for i in range(j + 1):
            cz[i] += c * math.comb(j, i) * F(8) ** i * F(-1) ** (j - i)
    return [float(c) for c in cz]


def yarn_asin(x, cz):
    t = abs(x)
    big = t > 0.5
    z = 0.5 * (1.0 - t) if big else t * t
    r = math.sqrt(z) if big else t
    p = cz[-1]
    for c in reversed(cz[:-1]):
        p = p * z + c
    q = r + r * z * p
    a = 0.5 * math.pi - 2.0 * q if big else q
    return math.copysign(a, x)


if __name__ == "__main__":
    cz = fit()
    for c in reversed(cz):
        print(repr(c))
    rel = ab = 0.0
    for i in range(200001):
        x = -1 + 2 * i / 200000
        d = abs(yarn_asin(x, cz) - math.asin(x))
        ab = max(ab, d)
        if x != 0:
            rel = max(rel, d / abs(math.asin(x)))
    print(f"largest error on [-1, 1]: relative {rel:.2e}, absolute {ab:.2e}")
