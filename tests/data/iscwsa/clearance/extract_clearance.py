#!/usr/bin/python3
"""Write the ISCWSA standard set of well paths for clearance scenarios as plain tables.

Reads the set as the welleng repository's tests carry it (its test data file
clearance_iscwsa_well_data.json, taken from the ISCWSA's "Standard set of wellpaths for
evaluating clearance scenarios", revision 4, 17 May 2017) and writes, beside this script:

  wells.csv       every well's stations with the set's position and 1-sigma (high side,
                  lateral, along hole) under ISCWSA MWD Rev4
  sf.csv          per offset well the separation factor at every reference-well station
  reference.json  the site (the set's header) in the layout of the example wells' files
  rule.json       the rule's constants and the wells' hole radii

Usage: extract_clearance.py clearance_iscwsa_well_data.json
"""
import json
import math
import pathlib
import sys

INCH_M = 0.0254


def main(src):
    d = json.load(open(src))
    out = pathlib.Path(__file__).resolve().parent
    wells = d["wells"]
    ref = wells["Reference well"]
    with open(out / "wells.csv", "w") as f:
        f.write("well,md,inclination_deg,azimuth_deg,north_m,east_m,tvd_m,sigma_h_m,sigma_l_m,sigma_a_m\n")
        for name, w in wells.items():
            for k in range(len(w["MD"])):
                f.write("{},{},{},{},{},{},{},{},{},{}\n".format(
                    name, w["MD"][k], w["IncDeg"][k], w["AziDeg"][k], w["N"][k], w["E"][k], w["TVD"][k],
                    w["sigmaH"][k], w["sigmaL"][k], w["sigmaA"][k]))
    with open(out / "sf.csv", "w") as f:
        f.write("offset_well,reference_md,separation_factor\n")
        for name, w in wells.items():
            if "SF" not in w:
                continue
            # The set's SF runs over the reference stations from the offset's first md on
            # (the sidetrack, well 10, from its kick-off point).
            mds = [m for m in ref["MD"] if m >= w["MD"][0]]
            assert len(mds) == len(w["SF"]), name
            for m, sf in zip(mds, w["SF"]):
                f.write("{},{},{}\n".format(name, m, sf))
    h = ref["header"]
    site = {
        "Well": "ISCWSA clearance set, reference well",
        "Latitude (deg)": h["latitude"],
        "G (m/s2)": h["G"],
        "Btotal (nT)": h["b_total"],
        "Dip (deg)": round(math.degrees(h["dip"]), 9),
        "Declination (deg)": h["declination"],
        "Convergence (deg)": h["convergence"],
        "Azimuth Ref": h["azi_reference"].upper(),
        "Depth Units": "m",
        "Vertical Inc Limit (deg)": round(math.degrees(h["vertical_inc_limit"]), 9),
    }
    json.dump({"well": site["Well"], "reference": site,
               "source": "standard-set-of-wellpaths-for-evaluating-clearance-scenarios-r4-17-may-2017.xlsx"},
              open(out / "reference.json", "w"), indent=1)
    a = d["acr"]
    rule = {
        "k": a["k"], "surface_margin_m": a["Sm"], "sigma_pa_m": a["sigmapa"],
        "reference_radius_m": round(a["reference_h_and_c"] / 2 * INCH_M, 6),
        "offset_radius_m": round(a["offset_h_and_c"] / 2 * INCH_M, 6),
        "hole_and_casing_diameters_in": {"reference": a["reference_h_and_c"], "offset": a["offset_h_and_c"]},
        "sidetrack": {"well": "10 - well", "kick_off_md_m": wells["10 - well"]["MD"][0]},
        "error_model": "ISCWSA MWD Rev4 (../mwd-rev4.example-1.model.csv)",
    }
    json.dump(rule, open(out / "rule.json", "w"), indent=1)


if __name__ == "__main__":
    main(sys.argv[1])
