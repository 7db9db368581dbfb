#!/usr/bin/python3
"""Checks a page of `omniloc report` against its results.json, and in a browser.

Usage: check_report.py REPORT_DIR [--browser] [--screenshot FILE] [--expect-figures]

- Every number on the page is a <span data-json=POINTER data-scale=S data-format=F> (see
  apps/omniloc/report_page.hpp): each must show printf's F of results.json's value x S ("n/a"
  for null), and no table cell may hold a number outside such a span.
- Every caption the report promises (CAPTIONS) is there, every <img> is an embedded PNG that
  decodes to a real size, and with --expect-figures every figure has its image.
- --browser: headless Chromium opens the page (file://), the page's own script counts the
  images that loaded and those that broke; the test saves a screenshot (--screenshot). Exit
  status 77 (ctest's skip) when Chromium is missing or cannot start.
Only the standard library: it runs with any python3.
"""
import argparse
import base64
import html.parser
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile

SKIP = 77

# The captions the page must have, by their opening words (the thesis's numbering).
CAPTIONS = (
    "Reproduction:", "Table 2.1:", "Fig. 2.3:", "Fig. 2.4:", "Table 3.1", "Table 3.2:",
    "Table 3.3:", "Table 3.4:", "Fig. 3.1:", "Fig. 3.2:", "Fig. 3.3:", "Fig. 5.10:",
    "Table 6.1:", "Table 6.2a:", "Table 6.2b:", "Fig. 6.1:", "Fig. 6.2:", "Fig. 6.3:",
    "Figs. 6.4 and 6.5:", "Table 6.3:", "Position and heading error against time",
    "NEES against time", "Covariance ellipses", "Tracker delay compensated or not",
    "Consistency matrix (beyond the thesis)", "Real-data accuracy",
)

NUMBER = re.compile(r"[-+]?\d+(\.\d+)?([eE][-+]?\d+)?")


class PageParser(html.parser.HTMLParser):
    """Collects the tagged numbers, captions, images, and table cells' untagged text."""

    def __init__(self):
        super().__init__()
        self.numbers = []  # (pointer, scale, format, text)
        self.captions = []
        self.images = []  # src
        self.figures = []  # (id, has_img, has_missing_note)
        self.untagged_cells = []
        self._span = None
        self._caption = None
        self._cell_depth = 0
        self._cell_text = []
        self._tagged_depth = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "span" and "data-json" in a:
            self._span = [a["data-json"], a["data-scale"], a["data-format"], ""]
            self._tagged_depth += 1
        elif tag in ("caption", "figcaption"):
            self._caption = ""
        elif tag == "img":
            self.images.append(a.get("src", ""))
            if self.figures:
                self.figures[-1][1] = True
        elif tag == "figure":
            self.figures.append([a.get("id", ""), False, False])
        elif tag == "p" and "missing" in a.get("class", "") and self.figures:
            self.figures[-1][2] = True
        elif tag == "td":
            self._cell_depth += 1
            self._cell_text = []

    def handle_endtag(self, tag):
        if tag == "span" and self._span is not None:
            self.numbers.append(tuple(self._span))
            self._span = None
            self._tagged_depth -= 1
        elif tag in ("caption", "figcaption") and self._caption is not None:
            self.captions.append(self._caption.strip())
            self._caption = None
        elif tag == "td":
            self._cell_depth -= 1
            text = "".join(self._cell_text)
            if NUMBER.search(text):
                self.untagged_cells.append(text.strip())

    def handle_data(self, data):
        if self._span is not None:
            self._span[3] += data
        if self._caption is not None:
            self._caption += data
        if self._cell_depth and self._span is None:
            self._cell_text.append(data)


def lookup(results, pointer):
    value = results
    for part in pointer.lstrip("/").split("/"):
        part = part.replace("~1", "/").replace("~0", "~")
        value = value[int(part)] if isinstance(value, list) else value[part]
    return value


def expected_text(value, scale, fmt):
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        value = int(value)
    return ("%." + fmt[1:] + ("e" if fmt[0] == "e" else "f")) % (float(value) * float(scale))


def png_size(data):
    if data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", data[16:24])


def check_page(report_dir, expect_figures):
    with open(os.path.join(report_dir, "results.json")) as f:
        results = json.load(f)
    with open(os.path.join(report_dir, "index.html"), encoding="utf-8") as f:
        page = PageParser()
        page.feed(f.read())
    errors = []
    for pointer, scale, fmt, text in page.numbers:
        try:
            want = expected_text(lookup(results, pointer), scale, fmt)
        except (KeyError, IndexError, ValueError) as e:
            errors.append(f"{pointer}: not in results.json ({e!r})")
            continue
        if text.strip() != want:
            errors.append(f"{pointer}: the page shows {text!r}, results.json gives {want!r}")
    # A cell may hold text with digits (a case name, a flag); only a bare number is untagged.
    for text in page.untagged_cells:
        if NUMBER.fullmatch(text):
            errors.append(f"a table cell shows {text!r} without its results.json pointer")
    for caption in CAPTIONS:
        if not any(c.startswith(caption) for c in page.captions):
            errors.append(f"no caption starting {caption!r}")
    for src in page.images:
        if not src.startswith("data:image/png;base64,"):
            errors.append(f"an image is not an embedded PNG: {src[:60]!r}")
            continue
        size = png_size(base64.b64decode(src.split(",", 1)[1]))
        if not size or min(size) < 50:
            errors.append(f"an embedded image does not decode to a PNG of a real size: {size}")
    for fig_id, has_img, has_note in page.figures:
        if not has_img and not has_note:
            errors.append(f"figure {fig_id} has neither an image nor a note saying why")
        if expect_figures and not has_img and "not-built" not in fig_id and \
                fig_id not in ("fig-consistency_matrix", "fig-recorded_data"):
            errors.append(f"figure {fig_id} has no image")
    print(f"check_report.py: {len(page.numbers)} numbers, {len(page.captions)} captions, "
          f"{len(page.images)} images checked")
    return errors, len(page.images)


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def check_browser(report_dir, screenshot, images):
    browser = chromium()
    if not browser:
        print("check_report.py: SKIP: no chromium (apt-get install chromium; scripts/setup.sh)")
        return None
    url = "file://" + os.path.abspath(os.path.join(report_dir, "index.html"))
    with tempfile.TemporaryDirectory() as profile:
        common = [browser, "--headless", "--disable-gpu", "--no-sandbox",
                  "--user-data-dir=" + profile, "--hide-scrollbars"]
        try:
            dom = subprocess.run(common + ["--virtual-time-budget=5000", "--dump-dom", url],
                                 capture_output=True, text=True, timeout=90)
        except (OSError, subprocess.TimeoutExpired) as e:
            print(f"check_report.py: SKIP: chromium did not start ({e})")
            return None
        if dom.returncode != 0 or "<body" not in dom.stdout:
            print("check_report.py: SKIP: chromium could not open the page:\n" + dom.stderr[-2000:])
            return None
        errors = []
        loaded = re.search(r'data-images-loaded="(\d+)"', dom.stdout)
        broken = re.search(r'data-images-broken="(\d+)"', dom.stdout)
        if not loaded or not broken:
            errors.append("the page's load script did not run in the browser")
        else:
            print(f"check_report.py: in chromium {loaded.group(1)} images loaded, "
                  f"{broken.group(1)} broken")
            if int(broken.group(1)) != 0 or int(loaded.group(1)) != images:
                errors.append(f"chromium: {loaded.group(1)} of {images} images loaded, "
                              f"{broken.group(1)} broken")
        for caption in CAPTIONS:
            if caption.split(":")[0] not in dom.stdout:
                errors.append(f"chromium's DOM lacks {caption!r}")
        if screenshot:
            os.makedirs(os.path.dirname(os.path.abspath(screenshot)), exist_ok=True)
            shot = subprocess.run(common + ["--screenshot=" + os.path.abspath(screenshot),
                                            "--window-size=1280,4000", url],
                                  capture_output=True, text=True, timeout=90)
            if shot.returncode != 0 or not os.path.exists(screenshot):
                errors.append("chromium wrote no screenshot: " + shot.stderr[-500:])
            else:
                print(f"check_report.py: screenshot {screenshot}")
        return errors


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report_dir")
    parser.add_argument("--browser", action="store_true")
    parser.add_argument("--screenshot")
    parser.add_argument("--expect-figures", action="store_true")
    args = parser.parse_args()
    errors, images = check_page(args.report_dir, args.expect_figures)
    if args.browser:
        browser_errors = check_browser(args.report_dir, args.screenshot, images)
        if browser_errors is None:
            for e in errors:
                print("check_report.py: " + e)
            return 1 if errors else SKIP
        errors += browser_errors
    for e in errors:
        print("check_report.py: " + e)
    print("check_report.py: " + ("FAILED" if errors else "OK"))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
