#!/bin/sh
# movie.sh DILATO MAKE_SERIES WORK — `dilato movie` end to end on a small series written by
# tests/make_movie_series.c (143 grains, 6 frames, grain 77 hot in frame 3):
#   a .png frame without ffmpeg on PATH: valid PNG (decoded by python3's zlib and struct,
#     CRCs checked; and by ffmpeg, to the same pixels, where installed), the size of the
#     layout, the hot grain drawn in the hot colour at its place, one hot grain's area of
#     that colour and none in frame 2; with --contacts, the sliding contact orange and the
#     others black at their midpoints;
#   an .mp4 and a .gif (where ffmpeg is installed): ffprobe's frame count, sizes (even for
#     H.264), codec and pixel format;
#   refusals with their messages and exit status: a missing or empty series, frames outside
#     it, bad options, a movie without ffmpeg (naming the Debian package), an ffmpeg that
#     fails and one stopped by SIGTERM (no output, no partial file, an older output kept),
#     --contacts on a series without a contact network.
# Skips the ffmpeg parts (not the test) with a message when ffmpeg is not installed.
. "$(dirname "$0")/lib.sh"
dilato=$1 make=$2 work=$3
dl_workdir "$work"
mkdir bin out || fail "cannot make $work/bin and $work/out"
"$make" s.h5 plain.h5 empty.h5 > geom.txt || fail "make_movie_series"
read L H HOT HX HY SX SY < geom.txt
# a PATH without ffmpeg (what the shell and python3 need only)
for t in sh python3 cat rm ls; do p=$(command -v $t) && ln -s "$p" bin/$t; done
have_ff=0
command -v ffmpeg > /dev/null 2>&1 && command -v ffprobe > /dev/null 2>&1 && have_ff=1

# ---- a PNG frame, without ffmpeg
PATH=$work/bin "$dilato" movie s.h5 --out out/f3.png --frame 3 --color hotspots --width 400 2> e.txt ||
  fail "png without ffmpeg: $(cat e.txt)"
grep -q "out/f3.png: frame 3 of 0..5, 400 x [0-9]* px" e.txt || fail "png summary: $(cat e.txt)"
PATH=$work/bin "$dilato" movie s.h5 --out out/f2.png --frame 2 --color hotspots --width 400 --quiet 2> e.txt ||
  fail "png frame 2: $(cat e.txt)"
[ ! -s e.txt ] || fail "--quiet printed: $(cat e.txt)"
cat > png.py <<'PY'
import struct, sys, zlib
def decode(path):
    d = open(path, 'rb').read()
    assert d[:8] == b'\x89PNG\r\n\x1a\n', 'signature'
    at, idat, w = 8, b'', None
    while at < len(d):
        n, = struct.unpack('>I', d[at:at + 4]); t = d[at + 4:at + 8]; body = d[at + 8:at + 8 + n]
        crc, = struct.unpack('>I', d[at + 8 + n:at + 12 + n])
        assert zlib.crc32(t + body) & 0xffffffff == crc, 'CRC of %s' % t
        if t == b'IHDR':
            w, h, depth, ctype, comp, filt, inter = struct.unpack('>IIBBBBB', body)
            assert (depth, ctype, comp, filt, inter) == (8, 2, 0, 0, 0), 'IHDR fields'
        elif t == b'IDAT': idat += body
        elif t == b'IEND': assert at + 12 + n == len(d), 'data after IEND'
        at += 12 + n
    raw, s, out, prev = zlib.decompress(idat), 3 * w, bytearray(), bytearray(3 * w)
    assert len(raw) == (s + 1) * h, 'inflated length'
    for j in range(h):
        f, row = raw[j * (s + 1)], bytearray(raw[j * (s + 1) + 1:(j + 1) * (s + 1)])
        for k in range(s):
            a = row[k - 3] if k >= 3 else 0; b = prev[k]; c = prev[k - 3] if k >= 3 else 0
            if f == 1: p = a
            elif f == 2: p = b
            elif f == 3: p = (a + b) // 2
            elif f == 4:
                q = a + b - c; pa, pb, pc = abs(q - a), abs(q - b), abs(q - c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            else: p = 0
            row[k] = (row[k] + p) & 255
        out += row; prev = row
    return w, h, bytes(out)
mode = sys.argv[1]
if mode == 'size':  # IHDR only
    d = open(sys.argv[2], 'rb').read(33)
    assert d[:8] == b'\x89PNG\r\n\x1a\n' and d[12:16] == b'IHDR', 'not a PNG'
    print(*struct.unpack('>II', d[16:24])); sys.exit(0)
w, h, px = decode(sys.argv[2])
if mode == 'check': print(w, h)
elif mode == 'raw': sys.stdout.buffer.write(px)
elif mode == 'hot':  # HX HY L: the hot colour at the grain's centre; pixels of that colour
    hx, hy, L = map(float, sys.argv[3:6])
    pad, wall, ts = max(4, w // 100), max(3, w // 160), max(1, round(w / 450))
    s = (w - 2 * pad - 2 * wall) / L
    px_x, px_y = int(pad + wall + s * hx), int(h - pad - wall - 0.5 - s * hy)
    at = 3 * (px_y * w + px_x)
    centre = tuple(px[at:at + 3])
    n = sum(1 for k in range(0, len(px), 3) if px[k:k + 3] == b'\xd5\x5e\x00')
    print(centre == (213, 94, 0), n, round(3.14159 * (0.45 * s - 0.7) ** 2 + 3.14159 * (3.5 * ts - 0.7) ** 2))
elif mode == 'at':  # L X Y ...: the colour at world points (x, y)
    L = float(sys.argv[3])
    pad, wall = max(4, w // 100), max(3, w // 160)
    s = (w - 2 * pad - 2 * wall) / L
    v = list(map(float, sys.argv[4:]))
    for x, y in zip(v[0::2], v[1::2]):
        at = 3 * (int(h - pad - wall - 0.5 - s * y) * w + int(pad + wall + s * x))
        print(*px[at:at + 3])
PY
python3 png.py check out/f3.png > size.txt || fail "python3 cannot decode out/f3.png"
read W Hpx < size.txt
[ "$W" = 400 ] || fail "png width $W, expected 400"
python3 png.py hot out/f3.png "$HX" "$HY" "$L" > hot3.txt || fail "hot check"
read centre n3 want < hot3.txt
[ "$centre" = True ] || fail "the hot grain's centre is not drawn in the hot colour ($(cat hot3.txt))"
# one hot grain and the legend's swatch (within 15 %), and only the swatch in frame 2
[ $((n3 * 100)) -ge $((want * 85)) ] && [ $((n3 * 100)) -le $((want * 115)) ] ||
  fail "frame 3: $n3 pixels of the hot colour, expected about $want (one grain and the legend)"
python3 png.py hot out/f2.png "$HX" "$HY" "$L" > hot2.txt || fail "hot check frame 2"
read centre2 n2 want2 < hot2.txt
[ "$centre2" = False ] && [ "$n2" -lt 60 ] || fail "frame 2 has hot pixels: $(cat hot2.txt)"
echo "movie.sh: png ok: $W x $Hpx, the hot grain drawn ($n3 px of the hot colour, expected ~$want)"
# the contact network: the sliding pair's midpoint in orange, a pair's and a floor contact's
# midpoints in black, over grains faded towards the paper
PATH=$work/bin "$dilato" movie s.h5 --out out/c3.png --frame 3 --contacts --width 400 --quiet ||
  fail "png with --contacts"
python3 png.py at out/c3.png "$L" "$SX" "$SY" 0.99950 0.5 0.5 0.25 > at.txt || fail "contacts check"
{ read r1 g1 b1; read r2 g2 b2; read r3 g3 b3; } < at.txt
[ $r1 -ge 200 ] && [ $g1 -ge 130 ] && [ $g1 -le 190 ] && [ $b1 -le 40 ] ||
  fail "the sliding contact's midpoint is $r1 $g1 $b1, not orange"
[ $r2 -le 60 ] && [ $g2 -le 60 ] && [ $b2 -le 60 ] && [ $r3 -le 60 ] && [ $g3 -le 60 ] && [ $b3 -le 60 ] ||
  fail "a contact's midpoint is not black: pair $r2 $g2 $b2, floor $r3 $g3 $b3"
echo "movie.sh: contacts ok (sliding $r1 $g1 $b1, pair $r2 $g2 $b2, floor $r3 $g3 $b3)"
# the default: the last frame, displacement on a log scale
PATH=$work/bin "$dilato" movie s.h5 --out out/last.png --log --quiet || fail "png of the last frame"
python3 png.py size out/last.png > size2.txt && read W2 H2 < size2.txt && [ "$W2" = 800 ] || fail "default width"

# ---- refusals
code() { "$@" > /dev/null 2> e.txt; echo $?; }
expect() { # STATUS TEXT CMD...
  st=$1 txt=$2; shift 2
  c=$(code "$@"); [ "$c" = "$st" ] || fail "$* exits $c, expected $st: $(cat e.txt)"
  grep -q -- "$txt" e.txt || fail "$*: message '$(cat e.txt)' lacks '$txt'"
}
expect 1 "nosuch.h5" "$dilato" movie nosuch.h5 --out out/x.png
expect 1 "holds no frame yet" "$dilato" movie empty.h5 --out out/x.png
expect 2 "its end 99 is past the last frame: s.h5 has 6 frames, 0..5" "$dilato" movie s.h5 --out out/x.gif --frames 0:99
expect 2 "frame 6 is outside the series" "$dilato" movie s.h5 --out out/x.png --frame 6
expect 2 "a .png holds one frame" "$dilato" movie s.h5 --out out/x.png --frames 1:3
expect 2 "must end in .mp4, .gif or .png" "$dilato" movie s.h5 --out out/x.avi
expect 2 "must be displacement, hotspots, id or none" "$dilato" movie s.h5 --out out/x.png --color speed
expect 2 "go with --color displacement" "$dilato" movie s.h5 --out out/x.png --color id --log
expect 2 "a log scale needs LO > 0" "$dilato" movie s.h5 --out out/x.png --log --range 0:1
expect 2 "64 ... 16384" "$dilato" movie s.h5 --out out/x.png --width 20
expect 2 "is for a .png" "$dilato" movie s.h5 --out out/x.mp4 --frame 2
expect 2 "--fps is for .mp4 and .gif" "$dilato" movie s.h5 --out out/x.png --fps 5
expect 2 "--out FILE is required" "$dilato" movie s.h5
expect 1 "nodir/x.mp4: cannot write in the folder nodir: No such file" "$dilato" movie s.h5 --out nodir/x.mp4
expect 1 "nodir/x.png: cannot write in the folder nodir" "$dilato" movie s.h5 --out nodir/x.png
expect 1 "plain.h5 has no contact network (a run writes it with output.contacts = true)" "$dilato" movie plain.h5 --out out/x.png --contacts
echo old > out/keep.mp4
expect 1 "not on PATH (Debian package ffmpeg" env PATH="$work/bin" "$dilato" movie s.h5 --out out/keep.mp4
[ "$(cat out/keep.mp4)" = old ] || fail "a refused movie touched the older output"
# an ffmpeg that fails after reading a little, and one that hangs until stopped
cat > bin/ffmpeg <<'SH'
#!/bin/sh
for a; do last=$a; done
: > "$last"
[ -z "$FAKE_HANG" ] || exec sleep 30
head -c 1000 > /dev/null
echo "fake ffmpeg: cannot encode" >&2
exit 3
SH
chmod +x bin/ffmpeg
ln -sf "$(command -v head)" bin/head
ln -sf "$(command -v sleep)" bin/sleep
expect 1 "ffmpeg failed (exit status 3" env PATH="$work/bin" "$dilato" movie s.h5 --out out/keep.mp4
[ "$(cat out/keep.mp4)" = old ] || fail "a failed ffmpeg replaced the older output"
PATH=$work/bin FAKE_HANG=1 "$dilato" movie s.h5 --out out/keep.gif --width 2000 2> e.txt &
pid=$!
i=0
until ls out/.keep.gif.partial-* > /dev/null 2>&1; do
  i=$((i + 1)); [ $i -le 100 ] || { kill $pid; fail "the hanging ffmpeg never started"; }
  sleep 0.1
done
kill -TERM $pid
wait $pid
rc=$?
[ $rc = 75 ] || fail "SIGTERM during a movie: exit $rc, expected 75: $(cat e.txt)"
grep -q "stopped by a signal; nothing written" e.txt || fail "SIGTERM message: $(cat e.txt)"
[ ! -e out/keep.gif ] || fail "a stopped movie left out/keep.gif"
rm -f bin/ffmpeg
left=$(ls -a out | grep partial)
[ -z "$left" ] || fail "partial files left: $left"
echo "movie.sh: refusals ok"

# ---- movies through ffmpeg
if [ $have_ff = 0 ]; then
  echo "movie.sh: ffmpeg/ffprobe not installed (Debian package ffmpeg): the MP4 and GIF parts skipped"
  echo "movie.sh: ok"
  exit 0
fi
probe() { ffprobe -v error -count_frames -select_streams v:0 \
  -show_entries stream=codec_name,width,height,pix_fmt,nb_read_frames -of csv=p=0 "$1"; }
"$dilato" movie s.h5 --out out/m.mp4 --width 401 --fps 5 --quiet 2> e.txt || fail "mp4: $(cat e.txt)"
p=$(probe out/m.mp4)
case $p in h264,402,*,yuv420p,6) ;; *) fail "mp4: ffprobe says '$p', expected h264,402,H,yuv420p,6" ;; esac
h=$(echo "$p" | cut -d, -f3)
[ $((h % 2)) = 0 ] || fail "mp4 height $h is odd"
"$dilato" movie s.h5 --out out/m.gif --frames 1:-1 --width 300 --color id --quiet 2> e.txt || fail "gif: $(cat e.txt)"
p=$(probe out/m.gif)
case $p in gif,300,*,4) ;; *) fail "gif: ffprobe says '$p', expected gif,300,H,,4" ;; esac
"$dilato" movie s.h5 --out out/keep.mp4 --frames 3 --quiet 2> e.txt || fail "mp4 over an older file: $(cat e.txt)"
p=$(probe out/keep.mp4)
case $p in h264,800,*,yuv420p,1) ;; *) fail "mp4 of one frame: '$p'" ;; esac
# ffmpeg decodes the PNG to the pixels python3 decoded
ffmpeg -v error -i out/f3.png -f rawvideo -pix_fmt rgb24 - > ff.raw || fail "ffmpeg cannot decode out/f3.png"
python3 png.py raw out/f3.png > py.raw
cmp -s ff.raw py.raw || fail "ffmpeg and python3 decode out/f3.png differently"
left=$(ls -a out | grep partial)
[ -z "$left" ] || fail "partial files left: $left"
echo "movie.sh: mp4 and gif ok ($(probe out/m.mp4); $(probe out/m.gif))"
echo "movie.sh: ok"
