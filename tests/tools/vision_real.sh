#!/bin/sh
# otf-vision on real frames from other groups (tests/data/real/README.md), against their
# references: the beads' manual counts, the example's own ring count, trackpy's walkthrough
# range for the dark particles, and the published track of the trapped bead.
# usage: vision_real.sh OTF_VISION DATA_DIR WORK_DIR
set -u
tool=$1 data=$2 work=$3
mkdir -p "$work"
status=0
fail() { echo "vision_real.sh: $*"; status=1; }

# count FILE [OPTIONS]: spheres, and those of the bright class (kind anchor), from the CSV
count() {
  f=$1; shift
  "$tool" detect "$data/$f" --csv "$@" > "$work/out.csv" 2> "$work/err" || { fail "$f: exit $?"; cat "$work/err"; return; }
  awk -F, 'NR > 1 { n++; if ($2 == "anchor") a++ } END { printf "%d %d\n", n, a }' "$work/out.csv"
}
# within VALUE LO HI NAME
within() {
  awk -v v="$1" -v lo="$2" -v hi="$3" 'BEGIN { exit !(v >= lo && v <= hi) }' || fail "$4 is $1, outside $2 to $3"
}

# Fluorescent beads, manual counts 98.8 +- 3.3 and 728.4 +- 33.7: the bright class within
# 10 % (the dim class is specks the counters did not count), all found within 30 %.
set -- $(count beads_large1.png); within "$2" 89 109 "beads_large1 bright class"; within "$1" 89 128 "beads_large1 count"
set -- $(count beads_large2.png); within "$2" 655 802 "beads_large2 bright class"; within "$1" 655 947 "beads_large2 count"
# 419.4 +- 28.1 beads of 1.5-2 px radius: within 10 % too.
set -- $(count beads_ch3.png); within "$2" 377 462 "beads_ch3 bright class"; within "$1" 377 545 "beads_ch3 count"
# Bright-field rings: the example's five colloids, each a bright-centre ring of radius 6-7 px.
for i in 0000 0001 0002; do
  "$tool" detect "$data/brightfield_$i.png" --csv > "$work/bf.csv" 2> "$work/err" || fail "brightfield_$i: exit $?"
  n=$(awk -F, 'NR > 1 && $3 == "bright-ring" && $6 > 5.5 && $6 < 7.5 { n++ } END { print n + 0 }' "$work/bf.csv")
  [ "$n" -eq 5 ] || fail "brightfield_$i: $n rings of radius 5.5-7.5 px, expected 5"
done
# Dark particles: trackpy's walkthrough finds 535-560 with minmass 20 on these frames.
set -- $(count bulk_water_000.png); within "$1" 480 800 "bulk_water_000 count"
grep -q ",dark-disc," "$work/out.csv" || fail "bulk_water_000: not found as dark discs"
# Without a fit (--refine radial), the same limits; and the spheres both find (within 3 px)
# where the fit puts them: 80 % within 1 px on the shallow dark particles (85 % measured),
# 90 % on beads_large2 (97 %).
# agree FITTED.csv RADIAL.csv: the percentage of the radial detections paired within 3 px
# that lie within 1 px
agree() {
  awk -F, 'FNR == 1 { next } FNR == NR { x[++n] = $4; y[n] = $5; next }
    { best = 1e9; for (k = 1; k <= n; k++) { d = ($4 - x[k])^2 + ($5 - y[k])^2; if (d < best) best = d }
      if (best < 9) { paired++; if (best < 1) within1++ } }
    END { print int(100 * within1 / (paired ? paired : 1)) }' "$1" "$2"
}
set -- $(count beads_large1.png --refine radial); within "$2" 89 109 "beads_large1 bright class, radial"; within "$1" 89 128 "beads_large1 count, radial"
set -- $(count beads_ch3.png --refine radial); within "$2" 377 462 "beads_ch3 bright class, radial"; within "$1" 377 545 "beads_ch3 count, radial"
for frame in bulk_water_000 beads_large2; do
  count $frame.png > /dev/null
  cp "$work/out.csv" "$work/fitted.csv"
  set -- $(count $frame.png --refine radial)
  awk -F, 'NR > 1 && int($NF / 4) % 2 == 0 { bad++ } END { exit bad > 0 }' "$work/out.csv" ||
    fail "$frame, radial: detections not flagged as unfitted (flag 4)"
  if [ $frame = bulk_water_000 ]; then
    within "$1" 480 800 "$frame count, radial"; least=80
    grep -q ",dark-disc," "$work/out.csv" || fail "$frame, radial: not found as dark discs"
  else
    within "$2" 655 802 "$frame bright class, radial"; within "$1" 655 947 "$frame count, radial"; least=90
  fi
  within "$(agree "$work/fitted.csv" "$work/out.csv")" $least 100 "$frame: radial centres within 1 px of the fitted ones (%)"
done
# The trapped bead: found in every one of the 40 frames, within 1.5 px of the published
# track (MATLAB's 1-based pixels), as a dark-centre ring.
"$tool" track "$data/trapped_bead_40.tif" --csv > "$work/track.csv" 2> "$work/err" || fail "track: exit $?"
awk -F'\t' 'NR > 1 { print NR - 2, $2 - 1, $3 - 1 }' "$data/trapped_bead_track.tsv" > "$work/ref.txt"
found=$(awk -F'[ ,]' 'FNR == NR { x[$1] = $2; y[$1] = $3; next }
  FNR > 1 && ($1 in x) { d = sqrt(($4 - x[$1])^2 + ($5 - y[$1])^2); if (d < 1.5 && !seen[$1]++) n++ }
  END { print n + 0 }' "$work/ref.txt" "$work/track.csv")
[ "$found" -eq 40 ] || fail "trapped bead: within 1.5 px of the published track in $found of 40 frames"
[ $status -eq 0 ] && echo "vision_real.sh: beads, rings, dark particles and the trapped bead as their references say"
exit $status
