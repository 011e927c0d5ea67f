"""Straight speed and turning radius of the paper's robot (T2) against stroke frequency.

Usage: python examples/frequency_sweep.py [--preset paper|literal] [--fin T2]
Prints a table and writes frequency_sweep.png.
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from foldfin import analyse, get_config, simulate  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="paper")
    parser.add_argument("--fin", default="T2")
    args = parser.parse_args()
    freqs = np.arange(0.5, 2.26, 0.25)
    speed, radius = [], []
    print(" f (Hz)  speed (m/s)  radius (m)")
    for f in freqs:
        base = get_config(args.preset, args.fin).with_overrides({"drive.frequency": float(f)})
        s = analyse(simulate(base))
        t = analyse(simulate(base.with_overrides({"drive.mode": "turn-left"})))
        speed.append(s.mean_speed_m_s)
        radius.append(t.turning_radius_m)
        print(f"{f:7.2f}  {s.mean_speed_m_s:11.4f}  {t.turning_radius_m:10.4f}")
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.5), constrained_layout=True)
    a.plot(freqs, speed, "o-")
    a.axhline(0.231, ls="--", c="k", label="paper, 0.75 Hz (Sec. 5.1)")
    a.set(xlabel="frequency (Hz)", ylabel="straight speed (m/s)")
    a.legend()
    b.plot(freqs, radius, "o-")
    b.axhspan(0.25, 0.33, color="k", alpha=0.1, label="paper band (Table IV)")
    b.set(xlabel="frequency (Hz)", ylabel="turning radius (m)")
    b.legend()
    fig.suptitle(f"foldfin {args.preset} preset, fin {args.fin}")
    fig.savefig("frequency_sweep.png", dpi=120)


if __name__ == "__main__":
    main()
