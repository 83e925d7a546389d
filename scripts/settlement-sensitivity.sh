#!/usr/bin/env bash
# The settlement-model sensitivity of docs/settlement-sensitivity.md: the classic study
# (examples/classic.toml) with its pier settlement (support 4) and as an abutment case
# (support 0), once per settlement.model (unilateral, linear, deck), into OUT/<case>-<model>/.
# The defaults are the REDUCED study of the page (220 km/h, 4 settlements, 32 realisations);
# the full classic grid is
#   REALISATIONS=1000 SPEEDS="160, 180, 200, 220" VALUES="0, 5, 10, 15, 20, 25, 30" \
#     scripts/settlement-sensitivity.sh results/sensitivity-full
# Needs build/release/ttb (scripts/build.sh release ttb). THREADS sets --threads. RAILS sets
# model.rails (default 1: the page's figures are of the one-rail model; classic.toml has 2).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/sensitivity}
realisations=${REALISATIONS:-32}
speeds=${SPEEDS:-220}
values=${VALUES:-0, 10, 20, 30}
threads=${THREADS:-2}
rails=${RAILS:-1}
ttb=build/release/ttb
[[ -x $ttb ]] || { echo "settlement-sensitivity: $ttb missing (scripts/build.sh release ttb)" >&2; exit 2; }
mkdir -p "$out"
for case_support in pier:4 abutment:0; do
  case_name=${case_support%%:*}
  support=${case_support##*:}
  for model in unilateral linear deck; do
    name="$case_name-$model"
    toml="$out/$name.toml"
    # classic.toml with the grid, the settled support and the support model replaced.
    sed -e "s/^name = .*/name = \"$name\"/" \
        -e "s/^speeds_kmh = .*/speeds_kmh = [$speeds]/" \
        -e "s/^rails = .*/rails = $rails/" \
        -e "s/^supports = .*/supports = [$support]/" \
        -e "s/^values_mm = .*/values_mm = [$values]\nmodel = \"$model\"/" \
        -e "s/^plots = .*/plots = false/" \
        -e "/^histograms = /d" \
        examples/classic.toml > "$toml"
    echo "== $name: speeds [$speeds], settlements [$values] mm, $realisations realisations"
    /usr/bin/time -f "   %e s wall, %U s user" \
      "$ttb" study "$toml" --realisations "$realisations" --threads "$threads" \
      --out "$out/$name" --force --no-plots
  done
done
echo "settlement-sensitivity: results in $out/<case>-<model>/ (percentiles.csv, allowable.csv)"
