#!/usr/bin/python3
"""Derives the constants of emulator/portable_math.hpp (docs/portable_math.md) with mpmath at 60 digits.

  tools/derive_portable_math.py

Prints, as C++ hex floats: the near-minimax polynomial of each function's reduced form (mpmath's
Chebyshev fit, lowest degree whose fit error is below the target; coefficients highest degree first),
atan(k/8) as a double and its rest, and the constants split for exact range reduction.
"""

import mpmath as mp

mp.mp.dps = 60


def fit(name, function, low, high, target):
    for terms in range(3, 20):
        coefficients, error = mp.chebyfit(function, [low, high], terms, error=True)
        if error < target:
            print(f"{name}: degree {terms - 1} on [{mp.nstr(low, 6)}, {mp.nstr(high, 6)}], "
                  f"fit error {mp.nstr(error, 3)}")
            print("    " + ", ".join(float(c).hex() for c in coefficients))
            return
    raise SystemExit(f"{name}: no fit below {target}")


def head(value, bits):
    """value truncated to `bits` significant bits, so that small multiples of it are exact."""
    exponent = mp.floor(mp.log(abs(value), 2))
    scale = mp.mpf(2) ** (bits - 1 - exponent)
    return mp.floor(value * scale) / scale


def main():
    two = mp.mpf(2)
    # Each interval a little wider than the reduction's, for its rounding. Targets: the fit's error
    # times the factor the term carries in the result stays below 2^-54 of the result.
    sin_range = (mp.pi / 4 * (1 + two ** -10)) ** 2
    fit("sin: S(z), sin r = r + r z S(z), z = r^2",
        lambda z: (mp.sin(mp.sqrt(z)) - mp.sqrt(z)) / z ** mp.mpf(1.5), 0, sin_range, two ** -56)
    fit("cos: C(z), cos r = 1 - z/2 + z^2 C(z)",
        lambda z: (mp.cos(mp.sqrt(z)) - 1 + z / 2) / z ** 2, 0, sin_range, two ** -57)
    fit("atan: A(z), atan u = u + u z A(z), |u| <= 1/16",
        lambda z: (mp.atan(mp.sqrt(z)) - mp.sqrt(z)) / z ** mp.mpf(1.5), 0,
        (mp.mpf(1) / 16 * (1 + two ** -8)) ** 2, two ** -50)
    half_ln2 = mp.log(2) / 2 * (1 + two ** -10)
    fit("exp: E(r), exp r = 1 + r + r^2 E(r), |r| <= ln2/2",
        lambda r: mp.mpf(0.5) if r == 0 else (mp.exp(r) - 1 - r) / r ** 2, -half_ln2, half_ln2, two ** -57)
    s_max = (mp.sqrt(2) - 1) / (mp.sqrt(2) + 1) * (1 + two ** -10)
    fit("log: L(w), log(1 + f) = 2 s + s w L(w), s = f / (2 + f), w = s^2",
        lambda w: (2 * mp.atanh(mp.sqrt(w)) - 2 * mp.sqrt(w)) / w ** mp.mpf(1.5), 0, s_max ** 2, two ** -52)
    print("atan(k/8), k = 0..8: double, rest")
    for k in range(9):
        value = mp.atan(mp.mpf(k) / 8)
        print(f"    {k}: {float(value).hex()}, {float(value - float(value)).hex()}")
    for name, value in [("pi/4", mp.pi / 4), ("pi/2", mp.pi / 2), ("pi", mp.pi), ("2 pi", 2 * mp.pi),
                        ("2/pi", 2 / mp.pi), ("ln2", mp.log(2)), ("1/ln2", 1 / mp.log(2)),
                        ("sqrt(1/2)", mp.sqrt(0.5))]:
        print(f"{name}: {float(value).hex()}, rest {float(value - float(value)).hex()}")
    first = head(mp.pi / 2, 33)
    second = head(mp.pi / 2 - first, 33)
    third = mp.pi / 2 - first - second
    print(f"pi/2 = {float(first).hex()} + {float(second).hex()} + {float(third).hex()} (33, 33 bits, rest)")
    first = head(mp.log(2), 32)
    print(f"ln2 = {float(first).hex()} + {float(mp.log(2) - first).hex()} (32 bits, rest)")
    print(f"exp overflows above {mp.nstr(mp.log(two ** 1024 * (1 - two ** -53)), 20)}, "
          f"is 0 below {mp.nstr(mp.log(two ** -1075), 20)}")


if __name__ == "__main__":
    main()
