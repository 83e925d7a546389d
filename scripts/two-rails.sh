#!/usr/bin/env bash
# The one- vs two-rail comparison of docs/two-rails.md: the classic study (examples/classic.toml)
# run once with model.rails = 1 (the vertical model, one rail for both) and once with
# model.rails = 2 (left and right rails, cars with roll, the German cross-level on), same seed,
# so realisation k has the same vertical irregularity in both; then
# plots/plot_two_rails.py draws the percentile curves of wheel_load_reduction,
# wheel_load_reduction_raw and wheelset_unloading against settlement into docs/img/.
# The defaults are the REDUCED study of the page (160 and 220 km/h, settlements 0, 10, 20 and
# 30 mm, 24 realisations per case: what fits a shared 2-core machine); the full classic grid is
#   REALISATIONS=1000 SPEEDS="160, 180, 200, 220" VALUES="0, 5, 10, 15, 20, 25, 30" \
#     scripts/two-rails.sh results/two-rails-full
# Needs build/release/ttb (scripts/build.sh release ttb; TTB names another binary). THREADS
# sets --threads; PNG_DIR where the figure goes (default: OUT).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/two-rails}
realisations=${REALISATIONS:-24}
speeds=${SPEEDS:-160, 220}
values=${VALUES:-0, 10, 20, 30}
threads=${THREADS:-2}
png_dir=${PNG_DIR:-$out}
ttb=${TTB:-build/release/ttb}
[[ -x $ttb ]] || { echo "two-rails: $ttb missing (scripts/build.sh release ttb)" >&2; exit 2; }
mkdir -p "$out"
for rails in 1 2; do
  name="rails-$rails"
  toml="$out/$name.toml"
  # classic.toml with the grid and the rail count replaced (cross_level stays as the file has
  # it: true; the one-rail model ignores it and rides the vertical profile alone).
  sed -e "s/^name = .*/name = \"$name\"/" \
      -e "s/^speeds_kmh = .*/speeds_kmh = [$speeds]/" \
      -e "s/^values_mm = .*/values_mm = [$values]/" \
      -e "s/^rails = .*/rails = $rails/" \
      -e "s/^plots = .*/plots = false/" \
      -e "/^histograms = /d" \
      examples/classic.toml > "$toml"
  grep -q "^rails = $rails\$" "$toml" || { echo "two-rails: no 'rails =' line in classic.toml" >&2; exit 2; }
  echo "== $name: speeds [$speeds], settlements [$values] mm, $realisations realisations"
  /usr/bin/time -f "   %e s wall, %U s user" \
    "$ttb" study "$toml" --realisations "$realisations" --threads "$threads" \
    --out "$out/$name" --force --no-plots
done
/usr/bin/python3 plots/plot_two_rails.py "$out" --png-dir "$png_dir"  # Debian's, with matplotlib
echo "two-rails: results in $out/rails-{1,2}/ (percentiles.csv, realisations.csv), figures in $png_dir"
