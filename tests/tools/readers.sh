#!/bin/sh
# otf-calibrate and otf-learn read every file format and text dialect to the same numbers,
# and refuse the bad ones with the exit code and message of expect.sh:
#   - tests/data/trace.csv rewritten as tab, semicolon and whitespace text, with a BOM, CRLF,
#     comments, quoted upper-case headers, and headerless (--column), and as HDF5, .npy,
#     .npz (numpy's own writer), MATLAB v5 and v7.3: psd gives the same stiffness from each;
#   - corrupt HDF5, a .npz without the named array, a .mat struct, a structured .npy, an
#     empty line inside the data, a short row, a repeated column, a NUL byte, /dev/zero.
# usage: readers.sh EXPECT_SH T_CALIBRATE T_LEARN MAKE_TEST_FILES PYTHON DATA_DIR WORK_DIR
set -u
expect=$1 calibrate=$2 learn=$3 make_files=$4 python=$5 data=$6 work=$7
rm -rf "$work"
mkdir -p "$work"
"$make_files" "$data/trace.csv" "$work" || exit 1
psd="psd --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20 --json"
failed=0 total=0

check() {  # check NAME EXIT PATTERN COMMAND...
  name=$1
  shift
  total=$((total + 1))
  if ! sh "$expect" "$@" > "$work/$name.log" 2>&1; then
    echo "FAIL $name"; cat "$work/$name.log"; failed=$((failed + 1))
  fi
}

stiffness() {  # the x stiffness of a psd run on a source, or "error"
  # shellcheck disable=SC2086
  "$calibrate" $psd "$@" 2>/dev/null | sed -n 's/.*"stiffness_pN_per_um": \([0-9.e+-]*\).*/\1/p'
}

# Text dialects, made from trace.csv.
t="$work/text"
mkdir -p "$t"
tr ',' '\t' < "$data/trace.csv" > "$t/tab.tsv"
tr ',' ';' < "$data/trace.csv" > "$t/semicolon.csv"
tr ',' ' ' < "$data/trace.csv" | sed 's/^/  /' > "$t/spaces.txt"
printf '\357\273\277' > "$t/bom.csv" && cat "$data/trace.csv" >> "$t/bom.csv"
sed 's/$/\r/' "$data/trace.csv" > "$t/crlf.csv"
{ echo "# recorded by a test"; echo "# 5 kHz"; sed '1s/.*/"X_UM","Y_um"/' "$data/trace.csv"; } > "$t/quoted.csv"
sed '1d' "$data/trace.csv" > "$t/headerless.csv"
sed '1d' "$data/trace.csv" | awk -F, '{ print $2 "," $1 }' > "$t/swapped.csv"

"$python" - "$data/trace.csv" "$work" <<'EOF' || exit 1
import sys
import numpy as np
xy = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1)
out = sys.argv[2]
np.save(f"{out}/x.npy", xy[:, 0])
np.save(f"{out}/xy.npy", xy)
np.save(f"{out}/x32.npy", xy[:, 0].astype(np.float32))
np.save(f"{out}/xy_fortran.npy", np.asfortranarray(xy))
np.savez(f"{out}/trace.npz", x_um=xy[:, 0], y_um=xy[:, 1])
np.savez_compressed(f"{out}/compressed.npz", x=xy[:, 0])
np.save(f"{out}/structured.npy", np.zeros(4, dtype=[("x_um", "f8"), ("y_um", "f8")]))
EOF

reference=$(stiffness "$data/trace.csv")
[ -n "$reference" ] || { echo "FAIL reference: no stiffness from trace.csv"; exit 1; }
same() {  # same NAME SOURCE [OPTIONS]: psd gives trace.csv's stiffness
  name=$1
  shift
  total=$((total + 1))
  got=$(stiffness "$@")
  if [ "$got" != "$reference" ]; then
    echo "FAIL $name: stiffness '$got', trace.csv gives '$reference'"
    # shellcheck disable=SC2086
    "$calibrate" $psd "$@" 2>&1 | head -5
    failed=$((failed + 1))
  fi
}
same tab "$t/tab.tsv"
same semicolon "$t/semicolon.csv"
same spaces "$t/spaces.txt"
same bom "$t/bom.csv"
same crlf "$t/crlf.csv"
same quoted_upper_case "$t/quoted.csv"
same headerless "$t/headerless.csv"
same headerless_column "$t/swapped.csv" --column 2
same column_by_name "$data/trace.csv" --column X_UM
same hdf5 "$work/trace.h5:/traces/x_um"
same hdf5_compound "$work/trace.h5:/table"
same npy "$work/x.npy"
same npy_2d "$work/xy.npy"
same npy_fortran "$work/xy_fortran.npy"
same npz "$work/trace.npz:x_um"
same npz_compressed "$work/compressed.npz"
same mat5 "$work/trace.mat:x"
same mat5_matrix "$work/trace.mat:xy"
same mat73 "$work/trace73.mat:x"
# float32 rounds the samples: close, not equal
check npy_float32 0 '"stiffness_pN_per_um": 10\.1[0-9]*' "$calibrate" $psd "$work/x32.npy"

# The bad ones.
check hdf5_corrupt 3 'corrupt\.h5: not a readable HDF5 file' "$calibrate" $psd "$work/corrupt.h5:/x"
check hdf5_no_dataset 3 "trace\.h5 has no dataset '/nope' \(it has: /table, /traces/x_um\)" "$calibrate" $psd "$work/trace.h5:/nope"
check hdf5_which 3 'trace\.h5 holds 2 datasets; name one' "$calibrate" $psd "$work/trace.h5"
check npz_missing 3 "trace\.npz has no array 'x' \(it has: x_um, y_um\)" "$calibrate" $psd "$work/trace.npz:x"
check mat_struct 3 "trace\.mat:s: a struct; save the numbers as a plain numeric variable" "$calibrate" $psd "$work/trace.mat:s"
check mat_missing 3 "trace\.mat has no variable 'v' \(it has: x, xy, s\)" "$calibrate" $psd "$work/trace.mat:v"
check npy_structured 3 'structured\.npy: a structured array' "$calibrate" $psd "$work/structured.npy"
check text_with_name 3 "names an array inside a file" "$calibrate" $psd "$data/trace.csv:x"
check column_out_of_range 2 '--column 3: .*trace\.csv:1 has 2 columns' "$calibrate" $psd "$data/trace.csv" --column 3
check column_unknown 2 "--column z: .* has no such column; its header has: x_um, y_um" "$calibrate" $psd "$data/trace.csv" --column z
{ head -5 "$data/trace.csv"; echo; sed -n '6,700p' "$data/trace.csv"; } > "$t/empty_line.csv"
check empty_line 3 'empty_line\.csv:6: an empty line inside the data' "$calibrate" $psd "$t/empty_line.csv"
{ head -5 "$data/trace.csv"; echo "0.01"; sed -n '6,700p' "$data/trace.csv"; } > "$t/short_row.csv"
check short_row 3 'short_row\.csv:6: 1 field; the header has 2' "$calibrate" $psd "$t/short_row.csv"
{ echo "x_um,X_UM"; sed '1d' "$data/trace.csv"; } > "$t/repeated.csv"
check repeated_column 3 "columns 1 and 2 are both named 'X_UM'" "$calibrate" $psd "$t/repeated.csv"
{ head -3 "$data/trace.csv"; printf '2\0003,1\n'; } > "$t/nul.csv"
check nul_byte 3 'nul\.csv:4: a NUL byte' "$calibrate" $psd "$t/nul.csv"
{ echo "trial,value"; echo "0x14,1"; } > "$t/hex.csv"
check hex_number 3 "hex\.csv:2, column 1 \(trial\): '0x14' is not a decimal number" "$learn" "$t/hex.csv"
{ echo "trial,value"; for i in 1 2 3 4 5; do echo "$i,${i}e-300"; done; echo "6,1e-323"; } > "$t/subnormal.csv"
check subnormal 3 "the values differ by less than double precision can square" "$learn" "$t/subnormal.csv"
check dev_zero 3 '/dev/zero:1: a NUL byte' timeout 10 "$calibrate" $psd /dev/zero
check dev_zero_learn 3 '/dev/zero:1: a NUL byte' timeout 10 "$learn" /dev/zero
check size_limit 3 'more than 1 MB of data, the input limit; raise it with --max-input-mb' "$calibrate" $psd "$work/diode_V.csv" --max-input-mb 1
check repeated_option 2 "option '--radius-um' is given twice \('1.75' and '2'\)" "$calibrate" $psd "$data/trace.csv" --radius-um 2
check learn_bogus 2 "unknown option '--bogus'" "$learn" --bogus
check learn_two_files 2 "takes one input file" "$learn" "$data/trials.csv" "$data/trials.csv"
check learn_npy 0 '"points_fitted": 20, "rows": "trial means"' sh -c "\"$python\" -c \"import numpy as np; np.save('$work/trials.npy', np.loadtxt('$data/trials.csv', delimiter=',', skiprows=1))\" && \"$learn\" \"$work/trials.npy\" --json"
check learn_h5_csv_equal 0 '"r2": 0\.97' "$learn" "$data/trials.csv" --json

# A file of 4 MB or more is parsed in two halves on two threads: trace.csv's rows 8 times
# over (262 145 lines, 5 MB). It reads to the same numbers as the same samples in a .npy,
# and its errors keep their line numbers and file order: one in the second half; one in
# each half (the first is reported); blank lines across the middle (the first of them).
{ head -1 "$data/trace.csv"; for i in 1 2 3 4 5 6 7 8; do sed '1d' "$data/trace.csv"; done; } > "$t/big.csv"
"$python" -c "import sys, numpy as np; np.save(sys.argv[2], np.loadtxt(sys.argv[1], delimiter=',', skiprows=1)[:, 0])" \
  "$t/big.csv" "$work/big.npy" || exit 1
reference=$(stiffness "$work/big.npy")
same big_text_in_two_halves "$t/big.csv"
awk 'NR == 250000 { $0 = "abc,1" } 1' "$t/big.csv" > "$t/big_bad.csv"
check big_bad_late 3 "big_bad\.csv:250000, column 1 \(x_um\): 'abc' is not a number" "$calibrate" $psd "$t/big_bad.csv"
awk 'NR == 100000 { $0 = "1,2,3" } NR == 250000 { $0 = "abc,1" } 1' "$t/big.csv" > "$t/big_two.csv"
check big_first_error_first 3 'big_two\.csv:100000: 3 fields; the header has 2' "$calibrate" $psd "$t/big_two.csv"
awk 'NR >= 100000 && NR <= 160000 { $0 = "" } 1' "$t/big.csv" > "$t/big_blank.csv"
check big_blank_across_the_middle 3 'big_blank\.csv:100000: an empty line inside the data' "$calibrate" $psd "$t/big_blank.csv"

echo "readers: $((total - failed)) passed, $failed failed"
[ "$failed" -eq 0 ]
