#!/usr/bin/python3
"""Numbers that name run directories, in one canonical form for every script and Makefile.

  canon.py --what NAME VALUE ...   prints the values canonical (6.80 -> 6.8, 1e3 -> 1000),
                                   separated by spaces; exits 2 naming the list on a value that
                                   is not a positive finite number, or on two that are one value

A study's list (S6_PRESSURES, S6_DIAMETERS, S1_TAUS, S3_L1S, S4_FACTORS, S7_KS_FACTORS) names one
directory per value: two spellings of one value would be two make targets writing one directory
at once. The Makefiles normalise each list once with this, and pipelines/s6/s6.py compares (p, d_c)
only in this form.
"""
import math
import sys


def fmt(x):
    """A value as it appears in a run directory name (6.8 -> '6.8', 1000 -> '1000', 3.8001 -> '3.8')."""
    return f"{round(float(x), 3):g}"


def numbers(text, what, who="canon"):
    """The positive numbers of a space-separated list, canonical (floats of fmt); SystemExit naming
    the list on a bad value, a value with more than 3 decimals (its directory name would round
    it), an empty list, or two values with one canonical form."""
    out, seen = [], {}
    for tok in text.split():
        try:
            x = float(tok)
        except ValueError:
            raise SystemExit(f"{who}: {what} must be numbers separated by spaces, got '{tok}' in '{text}'")
        if not (x > 0) or math.isinf(x):
            raise SystemExit(f"{who}: {what} must be positive finite numbers, got '{tok}' in '{text}'")
        key = fmt(x)
        if abs(float(key) - x) > 1e-9 * abs(x):
            raise SystemExit(f"{who}: {what}: '{tok}' has more than 3 decimals: a run directory is named by "
                             f"3 (it would be {key}); give the value with 3 decimals at most")
        if key in seen:
            raise SystemExit(f"{who}: {what}: '{seen[key]}' and '{tok}' are the same value ({key}): each value once")
        seen[key] = tok
        out.append(float(key))
    if not out:
        raise SystemExit(f"{who}: {what} must hold at least one number, got '{text}'")
    return out


def main(argv):
    if len(argv) < 2 or argv[0] != "--what":
        print(__doc__, file=sys.stderr)
        return 2
    try:
        print(" ".join(fmt(x) for x in numbers(" ".join(argv[2:]), argv[1])))
    except SystemExit as e:
        print(e, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
