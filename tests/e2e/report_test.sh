#!/usr/bin/env bash
# End-to-end checks of armrehab export, report and studies on bad input: one clear error line,
# a non-zero exit, and no study file created; then every command on a study and their output files.
# Usage: ARMREHAB=path/to/armrehab bash report_test.sh. The study is STUDY_DB if set, else a
# one-subject interaction check run here (about 7 s).
SUITE=report
source "$(dirname "$0")/lib.sh"

missing="$tmp/missing.db"
expect_error "export of a missing study" export "$missing" --csv "$tmp/csv"
expect_error "report of a missing study" report "$missing" --out "$tmp/report"
expect_error "studies list of a missing study" studies list "$missing"
expect_error "studies show of a missing study" studies show "$missing"
[[ ! -e "$missing" ]] && pass "a missing study is not created" || fail "a missing study is not created"
[[ ! -e "$tmp/csv" && ! -e "$tmp/report" ]] && pass "no output directory for a missing study" ||
  fail "no output directory for a missing study"

echo "not a database" >"$tmp/text.db"
expect_error "studies show of a text file" studies show "$tmp/text.db"
expect_error "studies list of a directory" studies list "$tmp"
: >"$tmp/empty.db"
expect_error "studies list of an empty file" studies list "$tmp/empty.db"
[[ ! -s "$tmp/empty.db" ]] && pass "an empty file is left empty" || fail "an empty file is left empty"

if [[ -z "${STUDY_DB:-}" ]]; then
  STUDY_DB="$tmp/interaction.db"
  expect_ok "study interaction, one subject" study interaction --db "$STUDY_DB" --subjects 1 --quiet
fi
if [[ -s "$STUDY_DB" ]]; then
  expect_ok "studies list" studies list "$STUDY_DB"
  expect_ok "studies show" studies show "$STUDY_DB"
  expect_ok "export" export "$STUDY_DB" --csv "$tmp/csv"
  [[ -s "$tmp/csv/trials.csv" ]] && pass "export writes trials.csv" || fail "export writes trials.csv"
  # trials.csv has a row per trial that studies list counts.
  listed=$("$ARMREHAB" studies list "$STUDY_DB" | awk 'NR > 3 { n += $(NF - 1) + $NF } END { print n + 0 }')
  rows=$(($(wc -l <"$tmp/csv/trials.csv") - 1))
  [[ $rows -eq $listed && $rows -gt 0 ]] && pass "trials.csv has a row per trial ($rows)" ||
    fail "trials.csv has a row per trial" "$rows rows, $listed trials listed"
  expect_ok "report" report "$STUDY_DB" --out "$tmp/report"
  [[ -s "$tmp/report/index.html" ]] && pass "report writes index.html" || fail "report writes index.html"
  empty=0
  for f in "$tmp"/report/*.png "$tmp"/report/*.svg; do
    [[ -s "$f" ]] || empty=1
  done
  [[ $empty -eq 0 ]] && pass "every figure file is non-empty" || fail "every figure file is non-empty"
  # Every <img src> of index.html exists.
  missing_img=0
  for src in $(grep -o 'src="[^"]*"' "$tmp/report/index.html" | sed 's/src="\(.*\)"/\1/'); do
    [[ -s "$tmp/report/$src" ]] || missing_img=1
  done
  [[ $missing_img -eq 0 ]] && pass "every image of index.html exists" || fail "every image of index.html exists"
else
  fail "a study to report on" "no study at $STUDY_DB"
fi

finish
