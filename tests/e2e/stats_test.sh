#!/usr/bin/env bash
# End-to-end checks of `armrehab stats wilcoxon`.
# Usage: ARMREHAB=path/to/armrehab bash stats_test.sh
SUITE=stats
JSON_PRELUDE='assert set(j) == {"n", "v", "p_value", "method", "correction"}, sorted(j)'
source "$(dirname "$0")/lib.sh"

# Hollander & Wolfe depression data, R's example(wilcox.test): V = 40, p = 0.03906 (20/512).
cat >"$tmp/hw.csv" <<EOF
first,second
1.83,0.878
0.50,0.647
1.62,0.598
2.48,2.05
1.68,1.06
1.88,1.29
1.55,1.06
3.06,3.14
1.30,1.29
EOF
expect_ok "wilcoxon hollander-wolfe" stats wilcoxon --csv "$tmp/hw.csv"
check_json "hollander-wolfe V = 40, p = 0.03906 exact" '
assert j["n"] == 9 and j["v"] == 40, j
assert abs(j["p_value"] - 20 / 512) < 1e-15 and round(j["p_value"], 5) == 0.03906, j
assert j["method"] == "Wilcoxon signed rank exact test" and j["correction"] is False, j'

# Ties and zeros, d = 2 -1 0 3 2 -2 1 4 0 2: n = 8, V = 30, sigma^2 = 51 - 66/48 = 49.625 (R's
# normal approximation with the tie correction), z = (30 - 18 - 0.5) / sigma.
printf 'a,b\n12,10\n10,11\n12,12\n16,13\n16,14\n13,15\n17,16\n21,17\n18,18\n21,19\n' >"$tmp/ties.csv"
expect_ok "wilcoxon ties and zeros" stats wilcoxon --csv "$tmp/ties.csv"
check_json "ties: normal approximation with continuity correction" '
z = 11.5 / math.sqrt(49.625)
p = math.erfc(z / math.sqrt(2))
assert j["n"] == 8 and j["v"] == 30, j
assert abs(j["p_value"] - p) < 1e-12 and abs(p - 0.1025786) < 1e-7, (j, p)
assert j["method"] == "Wilcoxon signed rank test with continuity correction", j
assert j["correction"] is True, j'

expect_ok "wilcoxon --no-correction" stats wilcoxon --csv "$tmp/ties.csv" --no-correction
check_json "ties: no continuity correction" '
p = math.erfc(12 / math.sqrt(49.625) / math.sqrt(2))
assert abs(j["p_value"] - p) < 1e-12 and abs(p - 0.0884827) < 1e-7, (j, p)
assert j["method"] == "Wilcoxon signed rank test" and j["correction"] is False, j'

# Forced exact with ties: 16 of the 256 sign patterns have V >= 30, p = 32/256.
expect_ok "wilcoxon --exact with ties" stats wilcoxon --csv "$tmp/ties.csv" --exact
check_json "ties: exact sign-flip permutation p = 0.125" '
assert j["v"] == 30 and j["p_value"] == 0.125, j
assert j["method"] == "exact sign-flip permutation test" and j["correction"] is False, j'

# Swapped columns: V = n(n+1)/2 - V = 5, same p.
printf 'second,first\n' >"$tmp/swap.csv"
tail -n +2 "$tmp/hw.csv" | awk -F, '{print $2 "," $1}' >>"$tmp/swap.csv"
expect_ok "wilcoxon swapped columns" stats wilcoxon --csv "$tmp/swap.csv"
check_json "swapped: V = 5, same p" 'assert j["v"] == 5 and abs(j["p_value"] - 20 / 512) < 1e-15, j'

# Bad input: one clear line on stderr, non-zero exit.
printf 'a\n1\n2\n' >"$tmp/one.csv"
printf 'a,b\n1,2\nnan,3\n' >"$tmp/nan.csv"
printf 'a,b\n1,1\n2,2\n' >"$tmp/zeros.csv"
printf 'a,b\n1,2\n3\n' >"$tmp/ragged.csv"
printf 'a,b\n' >"$tmp/header.csv"
printf 'a,b\n1,x\n' >"$tmp/text.csv"
expect_error "missing file" stats wilcoxon --csv "$tmp/no_such.csv"
expect_error "one column" stats wilcoxon --csv "$tmp/one.csv"
expect_error "NaN value" stats wilcoxon --csv "$tmp/nan.csv"
expect_error "all differences zero" stats wilcoxon --csv "$tmp/zeros.csv"
expect_error "ragged row" stats wilcoxon --csv "$tmp/ragged.csv"
expect_error "header only" stats wilcoxon --csv "$tmp/header.csv"
expect_error "non-number" stats wilcoxon --csv "$tmp/text.csv"
run stats wilcoxon
[[ $(rc) -ne 0 ]] && pass "missing --csv exits non-zero" || fail "missing --csv exits non-zero"

finish
