#!/usr/bin/python3
"""Independent oracle for the Butterworth designs: Debian's python3-scipy.

Usage: butterworth.py ORDER CUTOFF_HZ RATE_HZ prewarp|tustin
Prints the direct-form b coefficients on one line and a on the next.
  prewarp: scipy.signal.butter(N, fc, fs=fs)
  tustin:  the analog prototype at wc = 2 pi fc mapped by scipy.signal.bilinear (no pre-warping,
           the seed report's appendix A)
"""
import sys

import numpy as np
from scipy import signal


def main() -> None:
    order, fc, fs, mode = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
    if mode == "prewarp":
        b, a = signal.butter(order, fc, fs=fs)
    else:
        ba, aa = signal.butter(order, 2 * np.pi * fc, analog=True)
        b, a = signal.bilinear(ba, aa, fs=fs)
    print(" ".join(f"{x:.17g}" for x in b))
    print(" ".join(f"{x:.17g}" for x in a))


if __name__ == "__main__":
    main()
