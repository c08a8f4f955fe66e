#!/usr/bin/env bash
# End-to-end checks of the `niff2` command: the fixed forms and exit codes of shared/spec/CLI.md.
# Usage: cli_test.sh NIFF2_BINARY SHARED_DIR
set -uo pipefail
niff2=$1
shared=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0

check() {  # check NAME EXPECTED_RC COMMAND...
  local name=$1 want=$2
  shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  if [[ $rc -ne $want ]]; then
    echo "FAIL $name: exit $rc, expected $want"; sed 's/^/  | /' "$tmp/err" | head -5
    failures=$((failures + 1))
  else
    echo "ok   $name"
  fi
}
expect_out() {  # expect_out NAME GREP_PATTERN (on the last command's stdout)
  if grep -qE "$2" "$tmp/out"; then echo "ok   $1"; else
    echo "FAIL $1: stdout lacks /$2/"; head -5 "$tmp/out" | sed 's/^/  | /'
    failures=$((failures + 1))
  fi
}
expect_err() {  # expect_err NAME GREP_PATTERN (on the last command's stderr)
  if grep -qE -- "$2" "$tmp/err"; then echo "ok   $1"; else
    echo "FAIL $1: stderr lacks /$2/"; head -5 "$tmp/err" | sed 's/^/  | /'
    failures=$((failures + 1))
  fi
}
refuse_out() {  # refuse_out NAME GREP_PATTERN: the last command's stdout must not match
  if grep -qE -- "$2" "$tmp/out"; then
    echo "FAIL $1: stdout has /$2/"; grep -E -- "$2" "$tmp/out" | head -3 | sed 's/^/  | /'
    failures=$((failures + 1))
  else echo "ok   $1"; fi
}
refuse_err() {  # refuse_err NAME GREP_PATTERN: the last command's stderr must not match
  if grep -qE -- "$2" "$tmp/err"; then
    echo "FAIL $1: stderr has /$2/"; grep -E -- "$2" "$tmp/err" | head -3 | sed 's/^/  | /'
    failures=$((failures + 1))
  else echo "ok   $1"; fi
}

# rotate_x_patch IN OUT WHICH FIELD: a copy of a generated file with one RotateX key of its first
# AnimGroup rewritten (WHICH: first | last; FIELD: nan-value | key-2^25), for the defect checks.
rotate_x_patch() {
  python3 - "$@" <<'PY'
import struct, sys
src, dst, which, field = sys.argv[1:5]
d = bytearray(open(src, 'rb').read())
o = struct.unpack('>I', d[12:16])[0]
while struct.unpack('>I', d[o:o+4])[0] != 0x000c0000:  # the first AnimGroup
    o += struct.unpack('>I', d[o+8:o+12])[0]
n = struct.unpack('>I', d[o+12:o+16])[0]
block = o + 24 + 4 * n + 48  # its channel block: fixed part of 148 bytes, then the key arrays
rotate_axis, rotate_x = struct.unpack('>II', d[block+4:block+12])
key = block + 148 + 40 * rotate_axis + 16 * (0 if which == 'first' else rotate_x - 1)
if field == 'nan-value':  # a key is interpolation, key, value, differential
    struct.pack_into('>f', d, key + 8, float('nan'))
else:
    struct.pack_into('>I', d, key + 4, 1 << 25)
open(dst, 'wb').write(d)
PY
}

# The generated sample: written, read, valid, round-trips, samples.
check "make-sample" 0 "$niff2" make-sample "$tmp/demo.niff"
check "info generated" 0 "$niff2" info "$tmp/demo.niff"
expect_out "info lists AnimGroups" '^anim groups 8$'
check "validate generated" 0 "$niff2" validate --strict "$tmp/demo.niff"
check "roundtrip generated" 0 "$niff2" roundtrip "$tmp/demo.niff" "$tmp/demo2.niff"
check "roundtrip identical" 0 cmp "$tmp/demo.niff" "$tmp/demo2.niff"
for records in cubic keys quantised; do
  check "compile generated ($records)" 0 "$niff2" compile "$tmp/demo.niff" "$tmp/demo_$records.niffc" --records "$records"
  expect_out "compile summary ($records)" "demo_$records.niffc: 1 file, [0-9]+ nodes, [0-9]+ tracks \\([0-9]+ key, [0-9]+ quantised\\), [0-9]+ bytes \\([0-9]+ in memory\\)$"
  check "compiled file magic ($records)" 0 sh -c "head -c 8 '$tmp/demo_$records.niffc' | grep -q NIFF2CLP"
done
check "compile deterministic" 0 "$niff2" compile "$tmp/demo.niff" "$tmp/demo_again.niffc"
check "compile deterministic identical" 0 cmp "$tmp/demo_cubic.niffc" "$tmp/demo_again.niffc"
check "compile two files" 0 "$niff2" compile "$tmp/demo.niff" "$tmp/demo2.niff" "$tmp/two.niffc"
expect_out "compile two files summary" "2 files"
check "compile without output" 2 "$niff2" compile "$tmp/demo.niff"
check "compile missing input" 2 "$niff2" compile "$tmp/missing.niff" "$tmp/x.niffc"
expect_err "compile missing input form" "^error unreadable .*missing.niff:0x0"
check "compile bad records" 2 "$niff2" compile "$tmp/demo.niff" "$tmp/x.niffc" --records bogus
check "dump generated" 0 "$niff2" dump "$tmp/demo.niff"
expect_out "dump has channels" '"use_animation_channel"'
check "sample generated" 0 "$niff2" sample "$tmp/demo.niff" --frame 0 --frame 12.5 --engine reference
expect_out "sample JSON form" '^\{"files":\["[^"]*demo.niff"\],"frames":\[\{"frame":0\.0,"nodes":\[\{"file":0,"list":"obj","index":0,"name":"obj0","world":\['

# The bundled character and the main job (a short crowd demo and its picture).
root=$(cd "$(dirname "$0")/../../.." && pwd)
check "make-biped" 0 "$niff2" make-biped "$tmp/biped.niff"
check "make-biped reproduces data/biped.niff" 0 cmp "$tmp/biped.niff" "$root/data/biped.niff"
check "validate biped" 0 "$niff2" validate --strict "$root/data/biped.niff"
check "demo" 0 "$niff2" demo "$root/data/biped.niff" --instances 64 --seconds 0.5 --out "$tmp/crowd.png"
expect_out "demo prints its figures" 'ns per node per step'
check "demo wrote a picture" 0 test -s "$tmp/crowd.png"
check "demo refuses zero steps" 2 "$niff2" demo --seconds 0 --no-image
check "demo --blend" 0 "$niff2" demo --blend --instances 96 --seconds 4.2 --out "$tmp/blend.png"
expect_out "demo --blend prints both costs" '^blending: [1-9][0-9]* crossfades; median step [0-9.]+ ms against [0-9.]+ ms without'
check "demo --blend wrote a picture" 0 test -s "$tmp/blend.png"
check "bench" 0 "$niff2" bench --instances 4,16 --isa scalar --repetitions 2 --min-time 0.01 \
  --plot "$tmp/perf.svg" --json "$tmp/perf.json"
expect_out "bench prints a row per point" '^  scalar +16 '
check "bench wrote the chart" 0 grep -q 'class="series" data-series="scalar"' "$tmp/perf.svg"
check "bench wrote the points" 0 grep -q '"ns_per_node"' "$tmp/perf.json"
check "bench refuses an unknown ISA" 2 "$niff2" bench --isa neon --instances 4
check "bench refuses zero instances" 2 "$niff2" bench --instances 0

# glTF import and channel plots.
echo '{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"name":"A","translation":[1,2,3]}]}' >"$tmp/a.gltf"
check "import-gltf" 0 "$niff2" import-gltf "$tmp/a.gltf" "$tmp/a.niff"
check "import-gltf output valid" 0 "$niff2" validate --strict "$tmp/a.niff"
check "import-gltf unreadable" 2 "$niff2" import-gltf "$tmp/none.gltf" "$tmp/x.niff"
check "plot" 0 "$niff2" plot "$tmp/demo.niff" --group 0 --channel Translation --out "$tmp/c.svg"
check "plot wrote SVG" 0 grep -q "<svg" "$tmp/c.svg"
check "plot bad group" 2 "$niff2" plot "$tmp/demo.niff" --group 99 --channel Translation --out "$tmp/c.svg"
check "plot bad channel" 2 "$niff2" plot "$tmp/demo.niff" --group 0 --channel Rotation --out "$tmp/c.svg"

# ---- issue 14, the command line (h-cli) ------------------------------------------------------
# Item 1: every real-valued option of every subcommand refuses NaN, ±inf, a value that overflows a
# double and an empty value, with exit 2 and the option named. The options are found in each
# subcommand's --help (CLI11 prints FLOAT for a double), so an option added later is covered too.
declare -A base_args=(
  [demo]="-n 4 --no-image"
  [plot]="$tmp/demo.niff --group 0 --channel Translation --out $tmp/nan.svg"
  [sample]="$tmp/demo.niff"
  [bench]="--instances 4 --isa scalar --repetitions 1"
  [import-gltf]="$tmp/a.gltf $tmp/nan.niff"
)
real_options=0
for cmd in $("$niff2" --help | awk '/^Subcommands:/ {on = 1; next} on && NF {print $1}'); do
  for opt in $("$niff2" "$cmd" --help | grep -oE -- '--[a-z-]+ FLOAT' | cut -d' ' -f1); do
    real_options=$((real_options + 1))
    for value in nan inf -inf 1e400 ''; do
      # shellcheck disable=SC2086 # base_args are words
      check "$cmd $opt '$value' refused" 2 timeout 20 "$niff2" "$cmd" ${base_args[$cmd]:-} "$opt" "$value"
      expect_err "$cmd $opt '$value' names the option" "^$opt: "
    done
  done
done
# demo 5 (-s, --rate, --fps, --yaw, --pitch), plot 4, sample 1, bench 1, import-gltf 2.
check "every real option found in --help ($real_options)" 0 test "$real_options" -ge 13
check "demo --seconds 1e-400 (rounds to 0) still refused as zero steps" 2 \
  "$niff2" demo -n 4 -s 1e-400 --no-image
check "plot --width in range" 0 "$niff2" plot "$tmp/demo.niff" --group 0 --channel Translation \
  --out "$tmp/w.svg" --width 400

# Item 9, whole-number options: text, signs and fractions are named as such, not wrapped.
check "demo -n abc" 2 "$niff2" demo -n abc --no-image
expect_err "demo -n abc: not a whole number" '^--instances: "abc" is not a whole number'
check "plot --group -1" 2 "$niff2" plot "$tmp/demo.niff" --group -1 --channel Translation --out "$tmp/c.svg"
expect_err "plot --group -1: negative" '^--group: -1 is negative'
check "demo --figures 2.5" 2 "$niff2" demo -n 4 -s 0.05 --figures 2.5 --no-image
check "demo --seed -1" 2 "$niff2" demo -n 4 -s 0.05 --seed -1 --no-image
check "make-sample --objs 0" 2 "$niff2" make-sample "$tmp/z.niff" --objs 0
# Item 9: --tolerance 0 is refused with a short bound, not DBL_MAX in 300 digits.
check "import-gltf --tolerance 0" 2 "$niff2" import-gltf "$tmp/a.gltf" "$tmp/t.niff" --tolerance 0
expect_err "--tolerance 0: the bound" '^--tolerance: 0 is out of range: a finite number above 0'
check "--tolerance message is short" 0 test "$(wc -c <"$tmp/err")" -lt 200
# Item 9, the smaller ones.
check "unknown subcommand is named" 2 "$niff2" frobnicate
expect_err "unknown subcommand message" '^error usage: unknown subcommand "frobnicate"'
check "--version" 0 "$niff2" --version
expect_out "--version prints the version" '^niff2 [0-9]+\.[0-9]+\.[0-9]+$'
check "make-sample one Obj" 0 "$niff2" make-sample "$tmp/one.niff" --objs 1 --keys 1
check "info one Obj" 0 "$niff2" info "$tmp/one.niff"
expect_out "info: 1 element (singular)" '^  ObjList: 1 element, '
expect_out "info: 1 key (singular)" ': 1 key, frames '
refuse_out "info: no '1 elements'" '(^|[^0-9])1 (elements|keys|objs|bytes)'
python3 -c "import sys; d = bytearray(open(sys.argv[1], 'rb').read()); d[0:4] = b'\xff' * 4
open(sys.argv[2], 'wb').write(d)" "$tmp/demo.niff" "$tmp/version.niff"
check "info unknown version" 0 "$niff2" info "$tmp/version.niff"
expect_out "info says the version is unknown" '^version 0xffffffff .*not a NIFF version niff2 knows'
check "demo short run" 0 "$niff2" demo -n 4 -s 0.05 --no-image
refuse_out "demo wall time has digits" 'steps in 0\.00 s'
check "plot --channel in any case" 0 "$niff2" plot "$tmp/demo.niff" --group 0 --channel trANSlation \
  --out "$tmp/lc.svg"
expect_out "plot names the channel as spelled by the format" 'AnimGroup\[0\] Translation,'
# Item 3, CLI part: a NaN key value (RotateX[0] of AnimGroup[0], written over the generated
# sample) makes world entries that are not finite: sample exits 1 and names the node and frame;
# plot refuses the channel rather than draw NaN at 0.
rotate_x_patch "$tmp/demo.niff" "$tmp/nan.niff" first nan-value
for engine in fast reference; do
  check "sample NaN key, $engine: exit 1" 1 "$niff2" sample "$tmp/nan.niff" --frame 0 --frame 5 --engine $engine
  expect_err "sample NaN key, $engine: node and frame named" \
    '^error non-finite-world .*nan\.niff:0x0 obj\[0\] "obj0": the world matrix at frame 5 '
done
# Item 8: a last RotateX key past 2^24 (written over the generated file's last RotateX key of
# AnimGroup[0]): the fast sample warns that the reference engine's result is the one to trust,
# the reference sample does not.
rotate_x_patch "$tmp/demo.niff" "$tmp/far.niff" last key-2^25
check "validate key past 2^24: a warning" 0 "$niff2" validate "$tmp/far.niff"
expect_out "validate key past 2^24 names it" 'key-beyond-float-precision'
check "sample key past 2^24, fast" 0 "$niff2" sample "$tmp/far.niff" --frame 33554000
expect_err "sample key past 2^24, fast: the reference is to be trusted" \
  '^warning key-beyond-float-precision .*far\.niff:0x[0-9a-f]+ AnimList/AnimGroup\[0\]/RotateX\[[0-9]+\]: key 33554432 .*the one to trust'
check "sample key past 2^24, reference" 0 "$niff2" sample "$tmp/far.niff" --frame 33554000 --engine reference
refuse_err "sample key past 2^24, reference: no warning" 'key-beyond-float-precision'
check "plot NaN key refused" 1 "$niff2" plot "$tmp/nan.niff" --group 0 --channel RotateX --out "$tmp/nan.svg"
expect_err "plot NaN key: the key named" '^error non-finite-value .*AnimGroup\[0\]/RotateX\[0\]: '
check "plot NaN key: no picture" 1 test -e "$tmp/nan.svg"
check "plot another channel of that group" 0 "$niff2" plot "$tmp/nan.niff" --group 0 --channel Translation --out "$tmp/t.svg"
check "sample finite file still exits 0" 0 "$niff2" sample "$tmp/demo.niff" --frame 5
# Item 6: a picture that cannot be written is an error (the write to a full disk and the close
# are checked), not "picture: ..." with exit 0.
if [[ -w /dev/full ]]; then
  check "demo -o /dev/full fails" 2 "$niff2" demo -n 2 -s 0.05 -o /dev/full
  expect_err "demo -o /dev/full: why" '^error unwritable /dev/full:0x0 : cannot write the file: '
  refuse_out "demo -o /dev/full: no picture line" '^picture: '
fi
check "demo -o into a missing folder fails" 2 "$niff2" demo -n 2 -s 0.05 -o "$tmp/no/such/dir.png"
expect_err "demo -o missing folder: why" 'cannot open the file: '
# Item 7, make-sample part: sizes niff2 could not read back are refused before anything is built
# (1000 Objs x 10000 keys wrote 1.12 GB that info called too-large; larger ones hit bad_alloc).
check "make-sample 1000 x 10000 refused" 2 timeout 60 "$niff2" make-sample "$tmp/big.niff" --objs 1000 --keys 10000
expect_err "make-sample says the limit" '^error usage: 1000 Objs with 10000 keys per channel would write 1120064888 bytes, over the 1073741824 bytes niff2 reads; at most 9586 keys'
check "make-sample wrote nothing" 1 test -e "$tmp/big.niff"
check "make-sample 100000 x 100000 refused, no bad_alloc" 2 timeout 60 "$niff2" make-sample "$tmp/big.niff" --objs 100000 --keys 100000
expect_err "make-sample largest refused" '^error usage: 100000 Objs with 100000 keys'
# Item 2: bytes that are not UTF-8 (a Shift-JIS name, a file path) give valid JSON, escaped
# reversibly: each such byte as U+0080..U+00FF, the raw bytes in a sibling "<field>_hex".
python3 -c "import sys; d = open(sys.argv[1], 'rb').read(); i = d.index(b'obj0')
open(sys.argv[2], 'wb').write(d[:i] + b'\x83\x41j0' + d[i + 4:])" "$tmp/demo.niff" "$tmp/sjis.niff"
odd=$tmp/$'odd\xff'.niff
head -c 200 "$tmp/demo.niff" >"$odd"
json_check() {  # json_check NAME FIELD HEX: the last stdout is strict UTF-8 JSON with FIELD_hex HEX
  cp "$tmp/out" "$tmp/json"
  check "$1" 0 python3 - "$tmp/json" "$2" "$3" <<'PY2'
import codecs, json, sys
doc = json.loads(open(sys.argv[1], 'rb').read().decode('utf-8', errors='strict'))
field, want = sys.argv[2], sys.argv[3]
# The documented escape, written independently: each byte outside valid UTF-8 as U+00XX.
codecs.register_error('per_byte', lambda e: (''.join(map(chr, e.object[e.start:e.end])), e.end))
found = []
def walk(v):
    if isinstance(v, dict):
        if field + '_hex' in v:
            texts, hexes = v[field], v[field + '_hex']
            if not isinstance(hexes, list): texts, hexes = [texts], [hexes]
            found.extend(zip(texts, hexes))
        for x in v.values(): walk(x)
    elif isinstance(v, list):
        for x in v: walk(x)
walk(doc)
assert any(h == want for _, h in found), (want, found)
for text, h in found:
    assert bytes.fromhex(h).decode('utf-8', errors='per_byte') == text, (text, h)
PY2
}
check "dump Shift-JIS name" 0 "$niff2" dump "$tmp/sjis.niff"
json_check "dump: valid JSON, name_hex gives the bytes" name 83416a30
check "sample Shift-JIS name" 0 "$niff2" sample "$tmp/sjis.niff" --frame 0
json_check "sample: valid JSON, name_hex gives the bytes" name 83416a30
check "validate --json non-UTF-8 path" 2 "$niff2" validate --json "$odd"
json_check "validate --json: valid JSON, file_hex gives the path" file "$(printf '%s' "$odd" | od -An -tx1 | tr -d ' \n')"
check "sample non-UTF-8 path" 0 "$niff2" sample "$tmp/demo.niff" --frame 0
# ---- end of issue 14 (h-cli) -------------------------------------------------------------------

# Unreadable and invalid inputs, usage errors.
check "missing file" 2 "$niff2" info "$tmp/nope.niff"
head -c 200 "$tmp/demo.niff" >"$tmp/truncated.niff"
check "truncated file: validate" 2 "$niff2" validate "$tmp/truncated.niff"
check "truncated file: sample" 2 "$niff2" sample "$tmp/truncated.niff" --frame 0
printf 'not a niff file at all, no sir, not one bit of it; padding padding padding padding padding padding padding padding padding.' >"$tmp/text.niff"
check "not a NIFF file" 2 "$niff2" dump "$tmp/text.niff"
check "no subcommand" 2 "$niff2"
check "unknown subcommand" 2 "$niff2" frobnicate
check "sample without --frame" 2 "$niff2" sample "$tmp/demo.niff"
check "help" 0 "$niff2" --help

# A key order error, made by flipping the second key of the first channel of the sample to 0.
# The first AnimGroup's RotateX keys start 148 bytes into its NEB; find it through dump.
python3 - "$tmp/demo.niff" "$tmp/badkeys.niff" <<'PY'
import struct, sys
d = bytearray(open(sys.argv[1], 'rb').read())
# walk to AnimList (tag 0x000c0000), then AnimGroup[0]
o = struct.unpack('>I', d[12:16])[0]
while struct.unpack('>I', d[o:o+4])[0] != 0x000c0000:
    o += struct.unpack('>I', d[o+8:o+12])[0]
n = struct.unpack('>I', d[o+12:o+16])[0]
g = o + 24 + 4 * n
anim_num = struct.unpack('>I', d[g+28:g+32])[0]
assert anim_num == 0
neb = g + 48
key1 = neb + 148 + 16 + 4          # RotateX[1].key
struct.pack_into('>I', d, key1, 0)
open(sys.argv[2], 'wb').write(d)
PY
check "validate finds keys-not-increasing" 1 "$niff2" validate "$tmp/badkeys.niff"
expect_out "diagnostic line form" '^error keys-not-increasing .*badkeys\.niff:0x[0-9a-f]+ AnimList/AnimGroup\[0\]/RotateX\[1\]: '
check "validate --json" 1 "$niff2" validate --json "$tmp/badkeys.niff"
expect_out "JSON diagnostics" '"code": ?"keys-not-increasing"'

# Unreadable inputs (issue 14, items 4 and 5): every one gets the diagnostic form
# `error <code> <file>:0x0 : <message>` and exit 2, `validate` goes on with the other files, and
# the size limit (1 GiB) is checked before reading: from the size of a regular file, by a read
# that stops past the limit for anything else. A timeout turns a read without a bound into a
# failure instead of a hang.
expect_err() {  # expect_err NAME GREP_PATTERN (on the last command's stderr)
  if grep -qE "$2" "$tmp/err"; then echo "ok   $1"; else
    echo "FAIL $1: stderr lacks /$2/"; head -5 "$tmp/err" | sed 's/^/  | /'
    failures=$((failures + 1))
  fi
}
mkdir -p "$tmp/adir"
check "info on a directory" 2 "$niff2" info "$tmp/adir"
expect_err "directory: diagnostic form" "^error unreadable $tmp/adir:0x0 : cannot read the file: Is a directory\$"
check "info on a missing file" 2 "$niff2" info "$tmp/nope.niff"
expect_err "missing: diagnostic form" "^error unreadable $tmp/nope.niff:0x0 : cannot open the file: No such file or directory\$"
check "validate a directory and a good file" 2 "$niff2" validate "$tmp/adir" "$tmp/demo.niff" "$tmp/nope.niff"
expect_out "validate: the directory's line" "^error unreadable $tmp/adir:0x0 : cannot read the file: Is a directory\$"
expect_out "validate: the missing file's line" "^error unreadable $tmp/nope.niff:0x0 : cannot open the file: No such file or directory\$"
[[ $(wc -l <"$tmp/out") -eq 2 ]] && echo "ok   validate: the good file has no diagnostic" ||
  { echo "FAIL validate: expected exactly two lines"; failures=$((failures + 1)); }
check "validate --json with unreadable files" 2 "$niff2" validate --json "$tmp/adir" "$tmp/demo.niff"
cp "$tmp/out" "$tmp/validate.json"
check "validate --json is JSON" 0 python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))["diagnostics"]
assert [(x["code"], x["file"]) for x in d] == [("unreadable", sys.argv[2])], d
' "$tmp/validate.json" "$tmp/adir"
truncate -s 64G "$tmp/sparse.niff"
check "sparse 64 GiB file: refused from its size" 2 timeout 10 "$niff2" info "$tmp/sparse.niff"
expect_err "sparse: too-large before reading" "^error too-large $tmp/sparse.niff:0x0 : the file is 68719476736 bytes, more than the limit of 1073741824\$"
check "/dev/zero: a bounded read" 2 timeout 120 "$niff2" info /dev/zero
expect_err "/dev/zero: too-large" '^error too-large /dev/zero:0x0 : the input goes on past the limit of 1073741824 bytes$'
mkfifo "$tmp/pipe.niff"
timeout 10 sh -c 'cat "$1" >"$2"' sh "$tmp/demo.niff" "$tmp/pipe.niff" &
check "a FIFO is read" 0 timeout 10 "$niff2" validate --strict "$tmp/pipe.niff"
wait
check "import-gltf: sparse input refused from its size" 2 timeout 10 "$niff2" import-gltf "$tmp/sparse.niff" "$tmp/x.niff"
expect_out "import-gltf: too-large" 'too-large .*the file is 68719476736 bytes'

# Every real sample: reads, validates clean (docs/validation.md), round-trips byte-exact.
if [[ -d $shared/samples ]]; then
  for f in "$shared"/samples/*.nif*; do
    b=$(basename "$f")
    check "validate $b" 0 "$niff2" validate "$f"
    [[ -s $tmp/out ]] && { echo "FAIL validate $b printed diagnostics"; failures=$((failures + 1)); }
    check "roundtrip $b" 0 "$niff2" roundtrip "$f" "$tmp/rt"
    check "roundtrip $b identical" 0 cmp "$f" "$tmp/rt"
  done
  check "sample OyajiGirl" 0 "$niff2" sample "$shared/samples/OyajiGirl.niff" --frame 0 --frame 240 --loop
else
  echo "skip: $shared/samples absent, real-sample CLI checks not run"
fi
if [[ -d $shared/thirdparty/blend2niff ]]; then
  check "validate blend2niff (warnings only)" 0 "$niff2" validate "$shared"/thirdparty/blend2niff/*.nif
  expect_out "blend2niff header-size warning" '^warning anim-group-header-size '
  check "validate --strict blend2niff" 1 "$niff2" validate --strict "$shared"/thirdparty/blend2niff/2_static_object.nif
fi

# ---- The default (fast) engine's `sample` JSON against `--engine reference` -------------------
# Every entry within SEMANTICS §7's tolerance (tests/tools/cli/sample_within_tolerance.py).
sample_matches_reference() {  # sample_matches_reference NAME FILE SAMPLE_ARGS...
  local name=$1 file=$2
  shift 2
  if "$niff2" sample "$file" "$@" >"$tmp/fast.json" 2>"$tmp/err" &&
    "$niff2" sample --engine reference "$file" "$@" >"$tmp/reference.json" 2>>"$tmp/err" &&
    python3 "$(dirname "$0")/sample_within_tolerance.py" "$tmp/fast.json" "$tmp/reference.json" \
      >"$tmp/out" 2>>"$tmp/err"; then
    echo "ok   $name: $(cat "$tmp/out")"
  else
    echo "FAIL $name"; sed 's/^/  | /' "$tmp/err" | head -5
    failures=$((failures + 1))
  fi
}
sample_matches_reference "fast sample = reference, generated" "$tmp/demo.niff" \
  --frame -3 --frame 0 --frame 12.5 --frame 1000
sample_matches_reference "fast sample = reference, generated, looped" "$tmp/demo.niff" \
  --frame -3 --frame 12.5 --frame 1000 --loop
if [[ -d $shared/samples ]]; then
  for f in "$shared"/samples/*.nif*; do
    sample_matches_reference "fast sample = reference, $(basename "$f")" "$f" \
      --frame 0 --frame 7.25 --frame 240 --loop
  done
fi
# ---- end of the fast-engine block ----------------------------------------------------------

# ---- import-gltf: versions, buffer paths, non-finite errors, file names, --max-error ----------
# (issue 14 items 9 to 14; this block belongs to the glTF importer's owner)
corpus=$(cd "$(dirname "$0")/../../../fuzz/corpus/import_gltf" && pwd)
echo '{"asset":{"version":"1.0"},"scenes":[{"nodes":[0]}],"nodes":[{"name":"A"}]}' >"$tmp/v1.gltf"
check "import-gltf glTF 1.0 refused" 2 "$niff2" import-gltf "$tmp/v1.gltf" "$tmp/x.niff"
expect_out "import-gltf glTF 1.0 message" '^error unsupported-version asset.version: .*only glTF 2.x'
printf 'glTF\001\000\000\000\024\000\000\000\000\000\000\000\000\000\000\000' >"$tmp/v1.glb"
check "import-gltf GLB version 1 refused" 2 "$niff2" import-gltf "$tmp/v1.glb" "$tmp/x.niff"
expect_out "import-gltf GLB version 1 message" "unsupported-version $tmp/v1.glb: GLB header version 1"
echo '{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"/etc/passwd"}]}' >"$tmp/abs.gltf"
check "import-gltf absolute buffer path refused" 2 "$niff2" import-gltf "$tmp/abs.gltf" "$tmp/x.niff"
expect_out "import-gltf absolute buffer path message" '^error external-path buffers: buffer URI "/etc/passwd" is an absolute path'
if grep -q "mismatch\|got" "$tmp/out"; then echo "FAIL import-gltf refusal tells about /etc/passwd"; failures=$((failures + 1)); fi
echo '{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"../../x.bin"}]}' >"$tmp/up.gltf"
check "import-gltf .. buffer path refused" 2 "$niff2" import-gltf "$tmp/up.gltf" "$tmp/x.niff"
printf 'not json' >"$tmp/notjson.gltf"
check "import-gltf parse error" 2 "$niff2" import-gltf "$tmp/notjson.gltf" "$tmp/x.niff"
expect_out "import-gltf parse error names the file" "^error gltf-parse $tmp/notjson.gltf: "
check "import-gltf non-finite curve" 1 "$niff2" import-gltf "$corpus/regress_refinement_split_quadratic.glb" "$tmp/x.niff"
expect_out "import-gltf non-finite curve message" '^error value-range animations\[0\]\.channels\[1\]: '
check "import-gltf --max-error met" 0 "$niff2" import-gltf "$corpus/hierarchy_linear_step.gltf" "$tmp/x.niff" --max-error 0.01
expect_out "import-gltf --max-error says what it chose" '^max error 0.01 met at [0-9]+ fps \([0-9]+ x 30 fps\)$'
check "import-gltf --max-error not met" 1 "$niff2" import-gltf "$corpus/hierarchy_linear_step.gltf" "$tmp/x.niff" --max-error 1e-12
expect_out "import-gltf --max-error not met message" '^error max-error .*: no import rate from 30 to 480 fps'
check "import-gltf --max-error 0" 2 "$niff2" import-gltf "$corpus/hierarchy_linear_step.gltf" "$tmp/x.niff" --max-error 0

echo "$failures failure(s)"
[[ $failures -eq 0 ]]
