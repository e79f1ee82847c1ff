"""``harness site`` (issue "A benchmark others can submit to"): a static leaderboard over
results folders; in a real browser every table sorts, and every link resolves inside the site."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from harness.cli import main

REFERENCE = Path(__file__).resolve().parents[2] / "results" / "reference"
FOLDERS = ["halifax-traffic-rules-small", "offline-bc-small"]
CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")
                 if shutil.which(n)), None)


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site") / "site"
    argv = ["site", *(str(REFERENCE / f) for f in FOLDERS), str(REFERENCE / "sb3-comparison"),
            "--out", str(out)]
    assert main(argv) == 0
    return out


def _pages(site: Path) -> list[Path]:
    return sorted(site.rglob("index.html"))


def test_one_page_per_track_and_every_link_stays_inside_the_site(site, capsys):
    pages = _pages(site)
    assert len(pages) == 1 + len(FOLDERS)  # sb3-comparison is no run: skipped, and said so
    index = (site / "index.html").read_text()
    assert all(f'href=\'{f}/index.html\'' in index for f in FOLDERS)
    for page in [*pages, *site.rglob("report.html")]:
        for href in re.findall(r"href=['\"]([^'\"#]+)", page.read_text()):
            assert "://" not in href, (page, href)
            target = (page.parent / href).resolve()
            assert target.is_file() and site.resolve() in target.parents, (page, href)
    track = (site / "halifax-traffic-rules-small" / "index.html").read_text()
    assert "rule_16_iqm" in track and "[94.0, 98.3]" in track  # per-rule scores and intervals


def test_the_command_skips_a_folder_without_a_summary_and_says_so(tmp_path, capsys):
    assert main(["site", str(REFERENCE / "sb3-comparison"), str(REFERENCE / FOLDERS[1]),
                 "--out", str(tmp_path / "s"), "--no-reports"]) == 0
    assert "skipped" in capsys.readouterr().err
    assert main(["site", str(tmp_path / "missing"), "--out", str(tmp_path / "t")]) == 2


_PROBE = """<script>
window.addEventListener('load', function () {
  var out = [];
  Array.from(document.querySelectorAll('table.sortable')).forEach(function (t) {
    var heads = Array.from(t.tHead.rows[0].cells).map(function (c) { return c.textContent; });
    var col = heads.indexOf(heads.indexOf('ratd_iqm') >= 0 ? 'ratd_iqm' : 'rows');
    t.tHead.rows[0].cells[col].click();  // descending
    var v = Array.from(t.tBodies[0].rows).map(function (r) { return parseFloat(r.cells[col].dataset.v); });
    var down = v.every(function (x, i) { return i == 0 || v[i - 1] >= x; });
    t.tHead.rows[0].cells[col].click();  // ascending
    v = Array.from(t.tBodies[0].rows).map(function (r) { return parseFloat(r.cells[col].dataset.v); });
    var up = v.every(function (x, i) { return i == 0 || v[i - 1] <= x; });
    out.push(t.tBodies[0].rows.length + ':' + down + ':' + up);
  });
  document.title = 'PROBE ' + out.join(' ');
});
</script>"""


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (CI installs it: "
                                             "apt-get install -y chromium)")
def test_every_table_of_every_page_sorts_in_a_real_browser(site, tmp_path):
    for page in _pages(site):
        probe = page.with_name("probe.html")
        probe.write_text(page.read_text().replace("</body>", _PROBE + "</body>"))
        dom = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
                              "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}",
                              "--virtual-time-budget=5000", "--dump-dom", probe.as_uri()],
                             capture_output=True, text=True, timeout=120)
        probe.unlink()
        title = dom.stdout.split("<title>")[1].split("</title>")[0]
        tables = title.split()[1:]
        assert title.startswith("PROBE") and tables, (page, title)
        for t in tables:
            rows, down, up = t.split(":")
            assert int(rows) > 0 and down == up == "true", (page, t)
