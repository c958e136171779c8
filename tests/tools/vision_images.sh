#!/bin/sh
# otf-vision on files that are not good images: each must give exit code 3, a message that
# names the file, and nothing on stdout. Then the overlay: written, and itself a decodable
# image of the frame's size.
# usage: vision_images.sh OTF_VISION GOOD_FRAME WORK_DIR
set -u
tool=$1 good=$2 work=$3
mkdir -p "$work"
status=0
expect_bad() {
  "$tool" detect "$1" > "$work/out" 2> "$work/err"
  code=$?
  if [ $code -ne 3 ] || [ -s "$work/out" ] || ! grep -q "$(basename "$1")" "$work/err"; then
    echo "vision_images.sh: $2: exit $code, stdout $(wc -c < "$work/out") bytes, stderr:"
    cat "$work/err"; status=1
  fi
}
head -c 300 "$good" > "$work/truncated.png"
printf 'not an image\n' > "$work/text.png"
: > "$work/empty.png"
head -c 8 "$good" > "$work/header-only.png"
expect_bad "$work/truncated.png" "a truncated PNG"
expect_bad "$work/text.png" "a text file named .png"
expect_bad "$work/empty.png" "an empty file"
expect_bad "$work/header-only.png" "a PNG signature alone"
expect_bad "$work/does-not-exist.tiff" "a missing file"

rm -f "$work/overlay.png"
"$tool" detect "$good" --overlay "$work/overlay.png" > /dev/null || { echo "vision_images.sh: detect --overlay failed"; status=1; }
[ -s "$work/overlay.png" ] || { echo "vision_images.sh: no overlay written"; status=1; }
size_good=$("$tool" detect "$good" --json | grep -o '"width":[0-9]*,"height":[0-9]*')
size_overlay=$("$tool" detect "$work/overlay.png" --json | grep -o '"width":[0-9]*,"height":[0-9]*')
if [ -z "$size_good" ] || [ "$size_good" != "$size_overlay" ]; then
  echo "vision_images.sh: the overlay does not decode to the frame's size ($size_overlay vs $size_good)"
  status=1
fi
[ $status -eq 0 ] && echo "vision_images.sh: bad images refused with exit 3; overlay written and decodable"
exit $status
