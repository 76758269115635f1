#!/usr/bin/env python3
"""Regenerates this folder's network files from the shared balanced IEEE 123 data set.

Usage: convert_from_shared.py <shared ieee123 folder> <this folder>
Standard library only. Every choice it makes is listed in README.md (section "Conversion").
"""
import csv
import sys
from pathlib import Path


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def write(path, header, records):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(records)


def main(src, dst):
    src, dst = Path(src), Path(dst)
    buses = rows(src / "buses.csv")
    write(dst / "buses.csv", ["bus", "bus_type", "nominal_kv_ll", "p_load_pu", "q_load_pu"],
          [[b["bus"], b["bus_type"], b["nominal_kv_ll"], b["p_load_pu"], b["q_load_pu"]] for b in buses])

    branches = rows(src / "branches.csv")
    write(dst / "branches.csv", ["name", "element", "from_bus", "to_bus", "status", "r_pu", "x_pu", "length_ft"],
          [[b["name"], b["element"], b["from_bus"], b["to_bus"], b["status"], b["r_pu"], b["x_pu"],
            b["length_ft"] or 0] for b in branches])

    regs = rows(src / "regulators.csv")
    write(dst / "regulators.csv", ["name", "tap_step_pu", "tap_min", "tap_max", "tap_case_c"],
          [[r["name"], r["tap_step_pu"], -16, 16, r["tap_validation_case_C"]] for r in regs])

    caps = rows(src / "capacitors.csv")
    write(dst / "capacitors.csv", ["name", "bus", "q_pu_rated"],
          [[c["name"], c["bus"], c["q_pu_equivalent_at_1pu"]] for c in caps])

    ref = rows(src / "voltage_profile_reference.csv")
    cols = ["bus", "caseA_v_pu", "caseA_angle_deg", "caseB_v_pu", "caseB_angle_deg",
            "caseC_v_pu", "caseC_angle_deg", "caseC_v_pu_opendss_external"]
    write(dst / "voltage_profile_reference.csv", cols, [[r[c] for c in cols] for r in ref])


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
