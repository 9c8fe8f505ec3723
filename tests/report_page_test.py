#!/usr/bin/env python3
"""report.html in headless Chromium: the page loads without console errors, every picture it
links exists, and a screenshot shows the summary table, the SVG histograms and the hex cut view
(checked by their pixels). Usage: report_page_test.py HEXCYCLE SOURCE_DIR WORK_DIR.
Exits 77 (skipped) when Chromium is not installed."""
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib


def decode_png(path):
    """(width, height, rows of RGB tuples) of an 8-bit RGB or RGBA PNG, non-interlaced."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width, height, channels = 8, b"", 0, 0, 3
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour in (2, 6) and interlace == 0, "unsupported PNG layout"
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(height):
        f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - channels] if x >= channels else 0
            b = prev[x]
            c = prev[x - channels] if x >= channels else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x:x + 3]) for x in range(0, stride, channels)])
        prev = line
    return width, height, rows


def count_near(rows, rgb, tol):
    return sum(1 for row in rows for p in row if all(abs(p[k] - rgb[k]) <= tol for k in range(3)))


def longest_run(rows, rgb, tol):
    best = 0
    for row in rows:
        run = 0
        for p in row:
            run = run + 1 if all(abs(p[k] - rgb[k]) <= tol for k in range(3)) else 0
            best = max(best, run)
    return best


def main():
    binary, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if not chromium:
        print("chromium not installed: skipped")
        return 77
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    out = os.path.join(work, "out")
    subprocess.run([binary, "run", os.path.join(source, "configs", "default.json"), "-o", out], check=True)
    page = os.path.join(out, "report.html")
    html = open(page, encoding="utf-8").read()
    for src in re.findall(r'<img src="([^"]+)"', html):
        assert not os.path.isabs(src), src
        assert os.path.exists(os.path.join(out, src)), "missing picture " + src
    assert html.count('<svg class="hist"') == 4, "two charts per component"
    shot = os.path.join(work, "shot.png")
    run = subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                          "--enable-logging=stderr", "--v=0", "--window-size=1200,1400", "--screenshot=" + shot,
                          "file://" + os.path.abspath(page)], capture_output=True, text=True, timeout=120)
    console = [l for l in run.stderr.splitlines() if ":CONSOLE" in l]
    assert run.returncode == 0 and os.path.exists(shot), run.stderr[-2000:]
    assert not console, "console messages: " + "\n".join(console)
    width, height, rows = decode_png(shot)
    assert (width, height) == (1200, 1400), (width, height)
    # The summary table's header row (background #eee, the only th visible: the others are in
    # closed <details>) and its cell borders (#bbb) in long horizontal lines.
    assert count_near(rows, (238, 238, 238), 2) > 4000, "no summary table header"
    assert longest_run(rows, (187, 187, 187), 4) > 400, "no summary table borders"
    # The condition histogram's bars (rgb(90,120,170)): a block of them.
    assert count_near(rows, (90, 120, 170), 4) > 400, "no condition histogram bars"
    # The scaled-Jacobian histogram's best bin (0.9 to 1) in the colour of 0.95.
    assert count_near(rows, (61, 112, 169), 6) > 200, "no scaled Jacobian histogram bars"
    # The cut view: the colour bar's inverted-hex swatch (only the bar has it: no hex is inverted)
    # and the shaded faces coloured by quality, warm and cool, inside the picture.
    assert count_near(rows, (90, 20, 90), 12) >= 10, "no colour bar of the hex cut view"
    warm = sum(1 for row in rows for p in row if p[0] > 180 and p[1] > 150 and p[2] < 140)
    assert warm > 300, "no faces coloured by scaled Jacobian (%d warm pixels)" % warm
    print("report page: ok (%d x %d screenshot)" % (width, height))
    return 0


if __name__ == "__main__":
    sys.exit(main())
