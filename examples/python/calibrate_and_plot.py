#!/usr/bin/env python3
"""Calibrate a recording with hddcal and plot its corrected roll turn (the paper's Figs. 4-5).

Run it cell by cell in Jupyter (each "# %%" is a cell) or as a script:

    PYTHONPATH=build/python /usr/bin/python3 examples/python/calibrate_and_plot.py \
        tests/data/paper-unit.procedure.csv -o roll_turn.png

Without a recording it simulates the paper's procedure.
"""
# %% Imports and the recording
import argparse

import matplotlib.pyplot as plt  # without a display matplotlib falls back to Agg
import numpy as np

import hddcal

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("recording", nargs="?", help="procedure recording (CSV); default: simulated")
parser.add_argument("-o", "--output", default="roll_turn.png", help="figure to write (PNG, SVG, PDF)")
args, _ = parser.parse_known_args()

if args.recording:
    rec = hddcal.read_procedure(args.recording)
else:
    rec, _truth = hddcal.simulate("paper", seed=1)
print(rec)

# %% Calibrate (maximum likelihood) and show the angles with their 1σ
cal = hddcal.calibrate(rec, method="ml")
for name, s in cal["sensors"].items():
    m, sd = s["misalignment_deg"], s["sigma_deg"]
    print(f"{name:5s} " + "  ".join(f"{k} {m[k]:+.4f}±{sd[k]:.4f}°" for k in ("azimuth", "pitch", "roll")))

# %% The roll turn: raw readings and corrected vectors in the housing frame H
roll = np.array(rec.rotation) == "roll"
phi_deg = np.array([s["fitted_deg"] for s in cal["steps"] if s["rotation"] == "roll"])
order = np.argsort(phi_deg)
phi = np.radians(phi_deg[order])
curve = np.radians(np.linspace(0.0, 360.0, 361))

fig, axes = plt.subplots(len(rec.triads), 2, figsize=(11, 3.2 * len(rec.triads)), squeeze=False)
for row, name in enumerate(rec.triads):
    raw = rec.readings[roll, row, :][order]
    f_H = hddcal.correct(cal, name, raw)
    s = cal["sensors"][name]
    unit = s["unit"]
    # Expected in a roll turn: f_H = Tx(φ) f_W, so x is constant and (y, z) turn on a circle.
    f_W = np.array(s["field_W"])
    ey = np.cos(curve) * f_W[1] + np.sin(curve) * f_W[2]
    ez = -np.sin(curve) * f_W[1] + np.cos(curve) * f_W[2]
    ax = axes[row][0]
    ax.plot(np.degrees(curve), ey, "-", color="C0", lw=1, label="y expected")
    ax.plot(np.degrees(curve), ez, "-", color="C1", lw=1, label="z expected")
    ax.plot(np.degrees(phi), f_H[:, 1], "o", color="C0", ms=4, label="y corrected")
    ax.plot(np.degrees(phi), f_H[:, 2], "s", color="C1", ms=4, label="z corrected")
    ax.set(title=f"{name}: y and z in H during the roll turn", xlabel="roll angle φ (deg)", ylabel=unit)
    ax.legend(fontsize=7, ncol=2)
    ax = axes[row][1]
    offset_x = s["offset"][0]
    ax.plot(np.degrees(phi), raw[:, 0] - offset_x, "x--", color="C3", label="raw x − offset")
    ax.plot(np.degrees(phi), f_H[:, 0], "o-", color="C2", label="corrected x (H)")
    ax.axhline(f_W[0], color="k", lw=0.8, ls=":", label="expected (field x in W)")
    ax.set(title=f"{name}: x along the axis, should be constant", xlabel="roll angle φ (deg)", ylabel=unit)
    ax.legend(fontsize=7)
fig.tight_layout()

# %% Save
fig.savefig(args.output, dpi=110)
print(f"wrote {args.output}")
