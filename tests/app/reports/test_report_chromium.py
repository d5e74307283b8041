"""The sign-off report rendered by a real headless Chromium: a screenshot that is not blank, the
expected headings in the DOM, no page error in the browser's log, and a PDF of the page.

Skipped, saying why, where no Chromium binary is installed (CI installs the Debian package).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from umbilical_design.app.reports.html_report import HEADINGS

pytestmark = pytest.mark.slow      # a real browser per rig: the quick run leaves it to the full one

BINARIES = ("chromium", "chromium-headless-shell", "chromium-browser", "google-chrome")
TIMEOUT_S = 180

CHROMIUM = next((shutil.which(b) for b in BINARIES if shutil.which(b)), None)
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="no Chromium binary on PATH (tried "
                                    + ", ".join(BINARIES) + "); on Debian: apt-get install chromium")

# a line of the browser's log that is about the page: its console (the page has no script, so any
# message is the browser's about the page), an uncaught error, a resource that failed to load
PAGE_ERROR = re.compile(r"CONSOLE|Uncaught|net::ERR_|Failed to load resource|Refused to", re.IGNORECASE)
# the browser's own ERROR lines about this machine, not the page: no D-Bus system bus in a container;
# the compositor's frame clock read out of order on a loaded machine (its timing report)
MACHINE_ERROR = re.compile(r":ERROR:(dbus/|.*bus\.cc|components/viz/service/display/display\.cc:\d+\] Frame latency is negative)")


def _chromium(tmp: Path, *args: str) -> subprocess.CompletedProcess:
    """Headless Chromium with its own profile in ``tmp`` (root needs --no-sandbox; no GPU here; a
    container's small /dev/shm is not used)."""
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--hide-scrollbars",
           "--no-first-run",
           f"--user-data-dir={tmp / 'profile'}", "--enable-logging=stderr", "--v=0", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S)


def page_errors(log: str) -> list[str]:
    """The lines of a browser log that report an error of the page, or any ERROR not about the machine."""
    return [ln for ln in log.splitlines()
            if PAGE_ERROR.search(ln) or (":ERROR:" in ln and not MACHINE_ERROR.search(ln))]


def pdf_pages(data: bytes) -> int:
    """Page objects of a PDF (``/Type /Page``, not ``/Pages``); Chromium's PDFs keep them uncompressed."""
    return len(re.findall(rb"/Type\s*/Page(?![A-Za-z])", data))


@pytest.fixture(scope="module")
def rendered(shipped_report, tmp_path_factory):
    """The report written, screenshot, DOM and PDF of it, and the browser's logs."""
    name, _, _, report = shipped_report
    tmp = tmp_path_factory.mktemp(f"chromium_{name}")
    page = tmp / "report.html"
    page.write_text(report.html, encoding="utf-8")
    url = page.as_uri()
    shot = _chromium(tmp, "--window-size=1280,2400", f"--screenshot={tmp / 'shot.png'}", url)
    dom = _chromium(tmp, "--dump-dom", url)
    pdf = _chromium(tmp, "--no-pdf-header-footer", f"--print-to-pdf={tmp / 'report.pdf'}", url)
    return {"name": name, "report": report, "dir": tmp, "shot": tmp / "shot.png", "pdf": tmp / "report.pdf",
            "dom": dom.stdout, "logs": shot.stderr + dom.stderr + pdf.stderr,
            "codes": (shot.returncode, dom.returncode, pdf.returncode)}


def test_the_page_needs_no_network_and_no_script(shipped_report):
    _, _, _, report = shipped_report
    html = report.html
    assert "<script" not in html.lower() and "<link" not in html.lower() and "@import" not in html
    # every reference stays inside the page: fragments (#id in the SVGs) or inline data
    outside = [m for m in re.findall(r'(?:src|href)\s*=\s*"([^"]*)"', html) if not m.startswith(("#", "data:"))]
    assert not outside, outside[:5]
    assert "@media print" in html


@needs_chromium
def test_screenshot_is_not_blank(rendered):
    from matplotlib.image import imread

    assert rendered["codes"] == (0, 0, 0), rendered["logs"][-2000:]
    img = imread(rendered["shot"])                     # floats in [0, 1], (rows, cols, channels)
    grey = img[..., :3].mean(axis=2)
    assert grey.shape == (2400, 1280)
    # a blank page is one colour (std 0); text on white has a std of about 0.1 and more: 0.02 is
    # far below any page with content, far above a blank one
    assert grey.std() > 0.02, grey.std()
    assert (grey < 0.5).mean() > 0.005                 # some dark pixels: text, lines


@needs_chromium
def test_dom_holds_every_section_heading(rendered):
    dom = rendered["dom"]
    found = re.findall(r"<h2>(.*?)</h2>", dom)
    assert found == list(HEADINGS)
    assert "<svg" in dom and dom.count("<figure") == len(rendered["report"].figures)


@needs_chromium
def test_browser_logs_no_page_error(rendered):
    assert not page_errors(rendered["logs"]), page_errors(rendered["logs"])[:5]


@needs_chromium
def test_print_to_pdf_gives_the_pages(rendered):
    data = rendered["pdf"].read_bytes()
    assert data.startswith(b"%PDF-")
    # the whole page on A4: 122 criteria rows and five figures take more than a handful of pages
    assert pdf_pages(data) >= 5, pdf_pages(data)


@needs_chromium
def test_the_log_check_catches_a_page_error(tmp_path):
    """The check above can fail: a page whose script logs an error is caught."""
    page = tmp_path / "bad.html"
    page.write_text('<!DOCTYPE html><html><body><h1>x</h1><script>console.error("bad page")</script></body></html>')
    out = _chromium(tmp_path, "--dump-dom", page.as_uri())
    assert any("bad page" in ln for ln in page_errors(out.stderr)), out.stderr[-2000:]


def test_pdf_page_count_reads_page_objects_only():
    assert pdf_pages(b"<< /Type /Pages /Count 2 >> << /Type /Page >> <</Type/Page/Parent 1 0 R>>") == 2
