#!/usr/bin/env python3
"""Loads a canopy report in real headless Chromium and fails on any console error, page error,
failed request, request leaving the machine, or image that did not load; and unless the page
opens on its verdict card (the first section after the title, whole on the first 1400 x 900
screen) and ends on its provenance.

usage: check_report_browser.py REPORT_DIR [--expect-failure]

Chromium is Debian's (/usr/bin/chromium, started with --headless --no-sandbox --disable-gpu
--disable-background-networking), driven by Playwright from PyPI (no browser download).
--expect-failure inverts the verdict: CI runs it on a deliberately broken copy of the page to
show that the check can fail.
"""

import json
import pathlib
import sys
import tempfile

from playwright.sync_api import sync_playwright

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]


def check(report_dir: pathlib.Path) -> list[str]:
    page_file = report_dir / "index.html"
    expected = len(json.loads((report_dir / "report.json").read_text())["figures"])
    problems: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        page = browser.new_page(viewport={"width": 1400, "height": 900})
        page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
        page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
        page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url[:120]} ({r.failure})"))
        page.on("request", lambda r: problems.append(f"network request: {r.url[:120]}")
                if not r.url.startswith(("file:", "data:")) else None)
        page.goto(page_file.resolve().as_uri(), wait_until="load")
        images = page.evaluate(
            "() => Array.from(document.images).map(i => ({alt: i.alt, ok: i.complete && i.naturalWidth > 0, w: i.naturalWidth}))")
        broken = [i["alt"] for i in images if not i["ok"]]
        if broken:
            problems.append(f"{len(broken)} images did not load, first: {broken[0][:100]}")
        if len(images) != expected:
            problems.append(f"{len(images)} images in the page, report.json lists {expected} figures")
        headings = page.evaluate("() => Array.from(document.querySelectorAll('h2')).map(h => h.textContent)")
        for h in ["Requirements", "Failed runs", "Recontact", "Loads", "Deployment", "Touchdown", "Sensitivity", "Convergence"]:
            if h not in headings:
                problems.append(f"section missing: {h}")
        problems.extend(check_layout(page, headings))
        # the first screen, for a reader of the CI log (never into the report's own folder)
        page.screenshot(path=str(pathlib.Path(tempfile.gettempdir()) / f"canopy-{report_dir.resolve().parent.name}-{report_dir.name}-screenshot.png"))
        browser.close()
    print(f"browser: {page_file}: {len(images)} images, {len(images) - len(broken)} loaded, "
          f"{len(problems)} problems")
    return problems


def check_layout(page, headings: list[str]) -> list[str]:
    """The verdict card is the first thing after the title and fits the first screen; the
    provenance is the last section."""
    problems = []
    first = page.evaluate("""() => {
        const h1 = document.querySelector('body > h1');
        const next = h1 && h1.nextElementSibling;
        if (!next) return null;
        const box = next.getBoundingClientRect();
        return {tag: next.tagName, id: next.id, top: box.top + window.scrollY,
                bottom: box.bottom + window.scrollY, h1: h1 === document.body.firstElementChild};
    }""")
    if not first or not first["h1"]:
        problems.append("the page does not open on its title")
    elif first["tag"] != "SECTION" or first["id"] != "verdict":
        problems.append(f"the first section after the title is <{first['tag'].lower()} id={first['id']!r}>, not the verdict card")
    elif first["bottom"] > 900:
        problems.append(f"the verdict card ends {first['bottom']:.0f} px down: not on the first 1400 x 900 screen")
    if headings and headings[-1] != "Provenance":
        problems.append(f"the last section is {headings[-1]!r}, not Provenance")
    return problems


def main() -> int:
    report_dir = pathlib.Path(sys.argv[1])
    expect_failure = "--expect-failure" in sys.argv[2:]
    problems = check(report_dir)
    for p in problems[:20]:
        print("  " + p)
    if expect_failure:
        if problems:
            print("browser: the broken page was caught, as it must be")
            return 0
        print("browser: FAILED to notice a broken page")
        return 1
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
