#!/usr/bin/env bash
# End-to-end checks of `armrehab metrics`. Usage: ARMREHAB=path/to/armrehab bash metrics_test.sh
SUITE=metrics
source "$(dirname "$0")/lib.sh"

# Gaussian speed profile exp(-5 t^2), t = -1 .. 0.99 step 0.01 (fs = 100 Hz): the reference
# implementation's test value is SPARC = -1.41403.
python3 - "$tmp" <<'EOF'
import math, sys
d = sys.argv[1]
v = [math.exp(-5 * (-1 + 0.01 * k) ** 2) for k in range(200)]
open(d + "/gauss.csv", "w").write("".join("%.17g\n" % x for x in v))
open(d + "/gauss_header.csv", "w").write("speed\n" + "".join("%.17g\n" % x for x in v))
open(d + "/gauss_cols.csv", "w").write("t,speed\n" + "".join("%.2f,%.17g\n" % (-1 + 0.01 * k, x) for k, x in enumerate(v)))
bad = ["%.17g" % x for x in v]
bad[57] = "nan"
open(d + "/gauss_nan.csv", "w").write("\n".join(bad) + "\n")
# Minimum-jerk straight reach: D = 0.3 m along (2, 1, -2)/3 in T = 1 s, fs = 1000 Hz, 0.2 s rest after.
D, T, fs = 0.3, 1.0, 1000.0
u = (2 / 3, 1 / 3, -2 / 3)
home = (0.1, -0.2, 0.05)
rows = []
for k in range(1201):
    t = k / fs
    s = min(t / T, 1.0)
    x = D * (10 * s**3 - 15 * s**4 + 6 * s**5)
    rows.append((t, home[0] + x * u[0], home[1] + x * u[1], home[2] + x * u[2]))
with open(d + "/reach.csv", "w") as f:
    f.write("t,x,y,z\n" + "".join("%.9f,%.17g,%.17g,%.17g\n" % r for r in rows))
with open(d + "/reach_nan.csv", "w") as f:
    f.write("t,x,y,z\n" + "".join(("%.9f,nan,%.17g,%.17g\n" % (r[0], r[2], r[3])) if i == 400
                                  else "%.9f,%.17g,%.17g,%.17g\n" % r for i, r in enumerate(rows)))
with open(d + "/reach_jitter.csv", "w") as f:
    f.write("t,x,y,z\n" + "".join("%.9f,%.17g,%.17g,%.17g\n" % ((r[0] + 0.0003,) + r[1:] if i == 600 else r)
                                  for i, r in enumerate(rows)))
with open(d + "/reach_short.csv", "w") as f:
    f.write("t,x,y,z\n" + "".join("%.9f,%.17g,%.17g,%.17g\n" % r for r in rows[:800]))
EOF

expect_json "smoothness: Gaussian SPARC = -1.41403" \
  'assert abs(j["sparc"] - (-1.41403)) < 1e-5, j
assert j["sal"] < 0, j' \
  metrics smoothness --csv "$tmp/gauss.csv" --fs 100
sparc_plain=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["sparc"])' "$tmp/out" 2>/dev/null)
echo "     measured SPARC of the Gaussian: $sparc_plain"
expect_json "smoothness: header row accepted" 'assert abs(j["sparc"] - (-1.41403)) < 1e-5, j' \
  metrics smoothness --csv "$tmp/gauss_header.csv" --fs 100
expect_json "smoothness: named column" 'assert abs(j["sparc"] - (-1.41403)) < 1e-5, j' \
  metrics smoothness --csv "$tmp/gauss_cols.csv" --fs 100 --column speed
# SAL keeps its own parameters (fc 20 Hz, no threshold) whatever --fc and --amp-th say; --pad is shared.
expect_json "smoothness: --fc/--amp-th change sparc, not sal" \
  'assert abs(j["sparc"] - (-1.41403)) > 1e-4, j
assert abs(j["sal"] - (-1.9230633290622685)) < 1e-12, j' \
  metrics smoothness --csv "$tmp/gauss.csv" --fs 100 --fc 5 --amp-th 0.2
expect_json "smoothness: --pad applies to both" \
  'assert abs(j["sparc"] - (-1.41403)) > 1e-5, j
assert abs(j["sal"] - (-1.9230633290622685)) > 1e-5, j' \
  metrics smoothness --csv "$tmp/gauss.csv" --fs 100 --pad 1

# 1.875 D / T, within the Euler-difference bound 5 D h^2 / T^3 = 1.5e-6 m/s.
expect_json "reach: min-jerk peak speed, zero curvature and accuracy" \
  'D, T = 0.3, 1.0
assert abs(j["peak_speed"] - 1.875 * D / T) < 2e-6, j
assert abs(j["curvature"]) < 1e-9, j
assert abs(j["accuracy"] - 0.01) < 1e-9, j
assert abs(j["time_of_peak_speed"] - T * (0.5 - (1 - (1 - 4 * 0.003125 ** 0.5) ** 0.5) / 2)) < 2e-3, j
assert j["sparc"] < 0 and j["sal"] < 0, j
assert set(j) == {"peak_speed", "time_of_peak_speed", "sparc", "sal", "curvature", "accuracy"}, j' \
  metrics reach --csv "$tmp/reach.csv" --target 0.31,-0.1,-0.15
# A home off the line makes the curvature positive.
expect_json "reach: --home off the path gives curvature > 0" 'assert j["curvature"] > 1e-3, j' \
  metrics reach --csv "$tmp/reach.csv" --target 0.3,-0.1,-0.15 --home 0.1,0,0.05

expect_error "missing file" metrics smoothness --csv "$tmp/none.csv" --fs 100
expect_error "NaN row in speed" metrics smoothness --csv "$tmp/gauss_nan.csv" --fs 100
expect_error "unknown column" metrics smoothness --csv "$tmp/gauss_cols.csv" --fs 100 --column v
expect_error "two columns without --column" metrics smoothness --csv "$tmp/gauss_cols.csv" --fs 100
expect_error "fs <= 0" metrics smoothness --csv "$tmp/gauss.csv" --fs 0
expect_error "amp-th outside (0, 1)" metrics smoothness --csv "$tmp/gauss.csv" --fs 100 --amp-th 1.2
expect_error "pad outside [0, 10]" metrics smoothness --csv "$tmp/gauss.csv" --fs 100 --pad 11
expect_error "NaN row in reach" metrics reach --csv "$tmp/reach_nan.csv" --target 0,0,0
expect_error "non-uniform time" metrics reach --csv "$tmp/reach_jitter.csv" --target 0,0,0
expect_error "recording shorter than 1 s" metrics reach --csv "$tmp/reach_short.csv" --target 0,0,0
expect_error "bad target" metrics reach --csv "$tmp/reach.csv" --target 0,0
expect_error "reach without header" metrics reach --csv "$tmp/gauss.csv" --target 0,0,0

finish
