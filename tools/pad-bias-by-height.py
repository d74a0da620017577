#!/usr/bin/python3
"""The autopilot's estimate of where the vehicle is relative to the pad, against the truth, by
true height: the mean error north and east per 0.5 m band over every run of a `vtolpilot sim
--out DIR` campaign (DIR/runs/*.csv, the columns of sim/report.hpp's trajectory CSV).

    tools/pad-bias-by-height.py out/fault-matrix/sloped-pad

A bias that grows as the vehicle comes down is the pad estimate's, not the FC's drift."""
import csv
import glob
import sys


def main(out_dir):
    bands = {}
    for path in sorted(glob.glob(out_dir + "/runs/*.csv")):
        with open(path) as f:
            for r in csv.DictReader(f):
                if not r["rel_est_north_m"] or r["state"] == "standby":
                    continue
                band = min(int(float(r["height_m"]) * 2) / 2, 5.0)
                true_n = float(r["north_m"]) - float(r["pad_north_m"])
                true_e = float(r["east_m"]) - float(r["pad_east_m"])
                bands.setdefault(band, []).append((float(r["rel_est_north_m"]) - true_n,
                                                   float(r["rel_est_east_m"]) - true_e,
                                                   r["pad_seen"] == "1"))
    if not bands:
        sys.exit("no trajectory with an estimate under %s/runs" % out_dir)
    print("| true height (m) | ticks | estimate − truth, north (m) | east (m) | pad seen |")
    print("|---|---|---|---|---|")
    for band in sorted(bands):
        v = bands[band]
        n = len(v)
        print("| %.1f–%.1f | %d | %+.3f | %+.3f | %.0f %% |" %
              (band, band + 0.5, n, sum(x[0] for x in v) / n, sum(x[1] for x in v) / n,
               100.0 * sum(x[2] for x in v) / n))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
